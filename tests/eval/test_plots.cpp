// Histogram counting and the SVG plots: tags balance, every bar is parsed back and its length
// checked against its value.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <regex>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "objrecon/eval/plots.hpp"

namespace objrecon::eval {
namespace {

struct Bar {
  std::string series, label;
  double value = 0, x = 0, y = 0, width = 0, height = 0;
  long count = -1;  ///< data-count, histograms only
};

/// Attribute value with the XML entities of plots.cpp decoded.
std::string attr(const std::string& tag, const std::string& name) {
  const std::regex re(" " + name + "=\"([^\"]*)\"");
  std::smatch m;
  std::string v = std::regex_search(tag, m, re) ? m[1].str() : std::string();
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}}) {
    for (auto p = v.find(from); p != std::string::npos; p = v.find(from, p + 1)) v.replace(p, from.size(), to);
  }
  return v;
}

std::vector<Bar> bars(const std::string& svg) {
  std::vector<Bar> out;
  const std::regex re("<rect class=\"bar\"[^>]*/>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string t = it->str();
    Bar b;
    b.series = attr(t, "data-series");
    b.label = attr(t, "data-label");
    b.value = std::stod(attr(t, "data-value"));
    b.x = std::stod(attr(t, "x"));
    b.y = std::stod(attr(t, "y"));
    b.width = std::stod(attr(t, "width"));
    b.height = std::stod(attr(t, "height"));
    const std::string c = attr(t, "data-count");
    if (!c.empty()) b.count = std::stol(c);
    out.push_back(b);
  }
  return out;
}

/// One root <svg> element, every other element opened and closed in order, no stray '<' or '&'.
void expect_well_formed(const std::string& svg) {
  ASSERT_EQ(svg.rfind("<svg ", 0), 0u);
  ASSERT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  std::vector<std::string> stack;
  int roots = 0;
  const std::regex tag("<(/?)([a-zA-Z]+)([^<>]*?)(/?)>");
  std::size_t last = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tag); it != std::sregex_iterator(); ++it) {
    const std::string between = svg.substr(last, static_cast<std::size_t>(it->position()) - last);
    EXPECT_EQ(between.find('<'), std::string::npos) << between;
    EXPECT_EQ(std::regex_search(between, std::regex("&(?!(amp|lt|gt|quot);)")), false) << between;
    last = static_cast<std::size_t>(it->position() + it->length());
    const std::string name = (*it)[2];
    if ((*it)[1] == "/") {
      ASSERT_FALSE(stack.empty()) << "closing " << name;
      EXPECT_EQ(stack.back(), name);
      stack.pop_back();
    } else if ((*it)[4] != "/") {
      if (stack.empty()) ++roots;
      stack.push_back(name);
    }
  }
  EXPECT_TRUE(stack.empty());
  EXPECT_EQ(roots, 1);
  EXPECT_EQ(svg.find('<', last), std::string::npos);
}

/// All bars have length = value * one common scale (and the scale is positive).
void expect_proportional(const std::vector<Bar>& bs, bool horizontal) {
  double scale = 0;
  for (const Bar& b : bs) {
    if (b.value > 0) scale = (horizontal ? b.width : b.height) / b.value;
  }
  ASSERT_GT(scale, 0);
  for (const Bar& b : bs) {
    EXPECT_NEAR(horizontal ? b.width : b.height, b.value * scale, 2e-3 + 1e-6 * b.value * scale) << b.label;
  }
}

EvalReport timed(double k) {
  EvalReport r;
  r.stage_ms = {{"read", 2 * k}, {"segment", 10 * k}, {"vjtr", 40 * k}, {"bcc_drop", 5 * k}, {"write", 1 * k},
                {"total", 58 * k}};
  return r;
}

TEST(Histogram, CountsEveryValueOnceWithOverflowAndUnderflow) {
  Histogram h(0.0, 0.5, 40);
  EXPECT_DOUBLE_EQ(h.hi(), 20.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-2.0, 30.0);
  std::vector<std::size_t> brute(40, 0);
  std::size_t over = 0, under = 0;
  for (int i = 0; i < 5000; ++i) {
    const double x = d(rng);
    h.add(x);
    if (x < 0) {
      ++under;
    } else if (x >= 20) {
      ++over;
    } else {
      for (int b = 0; b < 40; ++b) brute[b] += (x >= 0.5 * b && x < 0.5 * (b + 1));
    }
  }
  EXPECT_EQ(h.counts, brute);
  EXPECT_EQ(h.overflow, over);
  EXPECT_EQ(h.underflow, under);
  EXPECT_EQ(h.total(), 5000u);
  // edges: a bin includes its lower edge; hi and +inf overflow; NaN is ignored
  Histogram e(0.0, 0.5, 40);
  e.add(0.5);
  e.add(20.0);
  e.add(std::numeric_limits<double>::infinity());
  e.add(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(e.counts[1], 1u);
  EXPECT_EQ(e.overflow, 2u);
  EXPECT_EQ(e.total(), 3u);
  h.add(e);
  EXPECT_EQ(h.total(), 5003u);
  EXPECT_THROW(h.add(Histogram(0.0, 1.0, 40)), std::invalid_argument);
  EXPECT_THROW(Histogram(0.0, 0.0, 4), std::invalid_argument);
  EXPECT_THROW(Histogram(0.0, 1.0, 0), std::invalid_argument);
}

TEST(Plots, StageBarsOnePerStageProportionalAndLabelled) {
  const std::string svg = stage_ms_svg({{"default", timed(1)}});
  expect_well_formed(svg);
  const auto bs = bars(svg);
  ASSERT_EQ(bs.size(), 5u);  // "total" is not a stage bar
  const std::vector<std::string> order = {"read", "segment", "vjtr", "bcc_drop", "write"};
  for (std::size_t i = 0; i < bs.size(); ++i) {
    EXPECT_EQ(bs[i].label, order[i]);
    if (i) {
      EXPECT_GT(bs[i].x, bs[i - 1].x);
    }
  }
  EXPECT_DOUBLE_EQ(bs[2].value, 40.0);
  expect_proportional(bs, false);
  for (const Bar& b : bs) EXPECT_NEAR(b.y + b.height, bs[0].y + bs[0].height, 1e-3);  // common baseline
  EXPECT_NE(svg.find(">40.0</text>"), std::string::npos);
  EXPECT_NE(svg.find(">5.00</text>"), std::string::npos);
  EXPECT_NE(svg.find("time, ms"), std::string::npos);
}

TEST(Plots, StageBarsOfSeveralSeriesShareTheScale) {
  EvalReport partial;
  partial.stage_ms = {{"vjtr", 7.0}};
  const std::string svg = stage_ms_svg({{"raw", timed(0.5)}, {"vjtr & bcc", timed(2)}, {"<odd>", partial}});
  expect_well_formed(svg);
  const auto bs = bars(svg);
  ASSERT_EQ(bs.size(), 11u);
  std::map<std::string, int> per_series;
  for (const Bar& b : bs) ++per_series[b.series];
  EXPECT_EQ(per_series["raw"], 5);
  EXPECT_EQ(per_series["vjtr & bcc"], 5);
  EXPECT_EQ(per_series["<odd>"], 1);
  expect_proportional(bs, false);
  EXPECT_NE(svg.find("&lt;odd&gt;"), std::string::npos);  // legend, escaped
}

TEST(Plots, ErrorHistogramsCountEverySampleAndTheOverflow) {
  EvalReport a, b;
  std::mt19937 rng(3);
  std::exponential_distribution<double> mm(0.25), pct(0.3);
  for (int i = 0; i < 3000; ++i) a.p2s_hist_mm.add(mm(rng));
  for (int i = 0; i < 200; ++i) a.seg_rel_hist_pct.add(pct(rng));
  for (int i = 0; i < 1000; ++i) b.p2s_hist_mm.add(2 * mm(rng));
  ASSERT_GT(a.p2s_hist_mm.overflow, 0u);
  const std::string svg = errors_svg({{"a", a}, {"b", b}});
  expect_well_formed(svg);
  const auto bs = bars(svg);
  ASSERT_EQ(bs.size(), 2u * 41 + 31);  // bins + overflow: a in both panels, b (no segments) in one
  // p2s is the upper panel: its baseline is that of the first bar.
  const auto upper = [&](const Bar& x) { return x.y + x.height < bs.front().y + bs.front().height + 1; };
  std::map<std::string, long> sum;
  std::map<std::string, long> overflow;
  for (const Bar& x : bs) {
    const std::string key = x.series + (upper(x) ? "/p2s" : "/seg");
    sum[key] += x.count;
    if (x.label == "overflow") overflow[key] = x.count;
  }
  EXPECT_EQ(sum["a/p2s"], 3000);
  EXPECT_EQ(sum["a/seg"], 200);
  EXPECT_EQ(sum["b/p2s"], 1000);
  EXPECT_EQ(sum["b/seg"], 0);
  EXPECT_EQ(overflow["a/p2s"], static_cast<long>(a.p2s_hist_mm.overflow));
  EXPECT_EQ(overflow["b/p2s"], static_cast<long>(b.p2s_hist_mm.overflow));
  // Bars show the share of the series' samples (%): value = 100 count / n, lengths on one scale per panel.
  std::vector<Bar> p2s_bars;
  for (const Bar& x : bs) {
    if (upper(x)) p2s_bars.push_back(x);
    const double n = x.series == "a" ? (upper(x) ? 3000 : 200) : 1000;
    if (x.count > 0) {
      EXPECT_NEAR(x.value, 100.0 * static_cast<double>(x.count) / n, 1e-5);
    }
  }
  ASSERT_EQ(p2s_bars.size(), 2u * 41);
  expect_proportional(p2s_bars, false);
  EXPECT_NE(svg.find("b (no samples)"), std::string::npos);
  EXPECT_NE(svg.find("distance to the posed mesh, mm"), std::string::npos);
}

TEST(Plots, CoverageBarsPerObjectWithMeanAndGoalLine) {
  EvalReport r;
  for (const auto& [id, name, cov] : std::vector<std::tuple<int, std::string, double>>{
           {2, "002_master_chef_can", 50.0}, {4, "004_sugar_box", 100.0}, {7, "007_tuna", 97.5}}) {
    ObjectRow o;
    o.class_id = static_cast<std::uint16_t>(id);
    o.name = name;
    o.coverage_pct = cov;
    r.objects.push_back(o);
  }
  r.mean.coverage_pct = (50.0 + 100.0 + 97.5) / 3;
  EvalReport other = r;
  other.objects.erase(other.objects.begin() + 1);  // 004 missing in the second series
  const std::string svg = coverage_svg({{"def", r}, {"raw", other}});
  expect_well_formed(svg);
  const auto bs = bars(svg);
  ASSERT_EQ(bs.size(), 4u + 3u);
  EXPECT_EQ(bs[0].label, "002_master_chef_can");
  EXPECT_EQ(bs.back().label, "Mean");
  EXPECT_DOUBLE_EQ(bs.back().value, r.mean.coverage_pct);
  expect_proportional(bs, true);
  for (std::size_t i = 1; i < bs.size(); ++i) EXPECT_GT(bs[i].y, bs[i - 1].y);  // rows top to bottom
  EXPECT_NE(svg.find("goal 95 %"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
}

TEST(Plots, EmptyInputGivesAValidPlotWithoutBars) {
  for (const std::string& svg : {stage_ms_svg({}), errors_svg({}), coverage_svg({}),
                                 stage_ms_svg({{"empty", EvalReport{}}}), errors_svg({{"empty", EvalReport{}}}),
                                 coverage_svg({{"empty", EvalReport{}}})}) {
    expect_well_formed(svg);
    EXPECT_TRUE(bars(svg).empty());
  }
  EXPECT_NE(stage_ms_svg({}).find("no data"), std::string::npos);
  EXPECT_NE(coverage_svg({}).find("no data"), std::string::npos);
  EXPECT_NE(errors_svg({}).find("no data"), std::string::npos);
}

TEST(Plots, BadParamsThrow) {
  PlotParams p;
  p.width = 100;
  EXPECT_THROW((void)stage_ms_svg({}, p), std::invalid_argument);
  p = PlotParams{};
  p.coverage_goal_pct = 120;
  EXPECT_THROW((void)coverage_svg({}, p), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::eval
