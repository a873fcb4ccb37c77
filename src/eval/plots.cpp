#include "objrecon/eval/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <locale>
#include <map>
#include <sstream>
#include <stdexcept>

namespace objrecon::eval {

namespace {

const char* const kPalette[] = {"#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2", "#b07aa1", "#9c755f"};

double dbl(std::size_t n) { return static_cast<double>(n); }

const char* colour(std::size_t i) { return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))]; }

std::string fmt(double x, int decimals) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << std::fixed << std::setprecision(decimals) << x;
  return os.str();
}

std::string escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// A tick step of 1, 2 or 5 x 10^k giving about `ticks` intervals up to `max`.
double nice_step(double max, int ticks) {
  const double raw = max / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

/// Axis top: a multiple of the tick step at or above max (1 when there is nothing to show).
double axis_max(double max, int ticks, double* step) {
  if (!(max > 0) || !std::isfinite(max)) max = 1;
  *step = nice_step(max, ticks);
  return std::ceil(max / *step - 1e-9) * *step;
}

int decimals_for(double step) { return step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9)); }

/// Minimal SVG text builder.
class Svg {
 public:
  Svg(int w, int h) {
    os_.imbue(std::locale::classic());
    os_ << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 "
        << w << ' ' << h << "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n"
        << "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" << w << "\" height=\"" << h
        << "\" fill=\"white\"/>\n";
  }
  void text(double x, double y, const std::string& s, const char* anchor = "start", int size = 12,
            const std::string& extra = "") {
    os_ << "<text x=\"" << fmt(x, 1) << "\" y=\"" << fmt(y, 1) << "\" font-size=\"" << size << "\" text-anchor=\""
        << anchor << "\"" << (extra.empty() ? "" : " ") << extra << ">" << escape(s) << "</text>\n";
  }
  void line(double x1, double y1, double x2, double y2, const std::string& style) {
    os_ << "<line x1=\"" << fmt(x1, 1) << "\" y1=\"" << fmt(y1, 1) << "\" x2=\"" << fmt(x2, 1) << "\" y2=\""
        << fmt(y2, 1) << "\" " << style << "/>\n";
  }
  void swatch(double x, double y, const char* fill) {
    os_ << "<rect class=\"legend\" x=\"" << fmt(x, 1) << "\" y=\"" << fmt(y, 1)
        << "\" width=\"12\" height=\"12\" fill=\"" << fill << "\"/>\n";
  }
  /// A data bar; `value` is what its length stands for.
  void bar(double x, double y, double w, double h, const char* fill, const std::string& series,
           const std::string& label, double value, const std::string& extra = "") {
    os_ << "<rect class=\"bar\" data-series=\"" << escape(series) << "\" data-label=\"" << escape(label)
        << "\" data-value=\"" << fmt(value, 6) << "\" x=\"" << fmt(x, 3) << "\" y=\"" << fmt(y, 3) << "\" width=\""
        << fmt(w, 3) << "\" height=\"" << fmt(h, 3) << "\" fill=\"" << fill << "\"" << (extra.empty() ? "" : " ")
        << extra << "/>\n";
  }
  void raw(const std::string& s) { os_ << s; }
  std::string finish() {
    os_ << "</svg>\n";
    return os_.str();
  }

 private:
  std::ostringstream os_;
};

void no_data(Svg& svg, double x, double y) { svg.text(x, y, "no data", "middle", 14, "fill=\"#888\""); }

/// Legend, one entry per series, from (x, y) downwards.
void legend(Svg& svg, double x, double y, const std::vector<std::string>& entries) {
  for (std::size_t i = 0; i < entries.size(); ++i) {
    svg.swatch(x, y + 18.0 * dbl(i), colour(i));
    svg.text(x + 18, y + 18.0 * dbl(i) + 11, entries[i], "start", 12);
  }
}

/// Value axis along y for a vertical plot area [left, right] x [top, bottom]; returns units per pixel scale.
double y_axis(Svg& svg, double left, double right, double top, double bottom, double max, const std::string& title) {
  double step = 1;
  const double top_v = axis_max(max, 5, &step);
  const int dec = decimals_for(step);
  for (double v = 0; v <= top_v + step * 1e-6; v += step) {
    const double y = bottom - (bottom - top) * v / top_v;
    svg.line(left, y, right, y, "stroke=\"#ddd\" stroke-width=\"1\"");
    svg.text(left - 6, y + 4, fmt(v, dec), "end", 11);
  }
  svg.line(left, top, left, bottom, "stroke=\"#333\" stroke-width=\"1\"");
  svg.line(left, bottom, right, bottom, "stroke=\"#333\" stroke-width=\"1\"");
  const double cy = (top + bottom) / 2;
  svg.text(0, 0, title, "middle", 12, "transform=\"translate(" + fmt(left - 46, 1) + " " + fmt(cy, 1) + ") rotate(-90)\"");
  return (bottom - top) / top_v;
}

const std::vector<std::string>& known_stages() {
  static const std::vector<std::string> stages = {"read", "segment", "vjtr", "bcc_drop", "write"};
  return stages;
}

/// One histogram panel in [left, right] x [top, bottom].
void histogram_panel(Svg& svg, const std::vector<PlotSeries>& series, bool p2s, double left, double right, double top,
                     double bottom) {
  const auto hist = [&](const PlotSeries& s) -> const Histogram& { return p2s ? s.report.p2s_hist_mm : s.report.seg_rel_hist_pct; };
  const char* unit = p2s ? "mm" : "%";
  svg.text((left + right) / 2, top - 14,
           p2s ? "Point-to-surface error" : "Segment-length error e_j, Eq. (15)", "middle", 14, "font-weight=\"bold\"");
  // The first series with samples defines the bins; series without samples or with other bins get no bars.
  std::vector<std::size_t> drawn;
  std::vector<std::string> entries(series.size());  // by series index, so colours match
  double max_share = 0;
  const Histogram* first = nullptr;
  for (const auto& s : series) {
    if (hist(s).total() > 0 && !first) first = &hist(s);
  }
  for (std::size_t i = 0; i < series.size() && first; ++i) {
    const Histogram& h = hist(series[i]);
    const double n = static_cast<double>(h.total());
    if (n == 0 || h.lo != first->lo || h.bin_width != first->bin_width || h.counts.size() != first->counts.size()) {
      entries[i] = series[i].name + " (no samples)";
      continue;
    }
    drawn.push_back(i);
    for (const std::size_t c : h.counts) max_share = std::max(max_share, 100.0 * dbl(c) / n);
    max_share = std::max(max_share, 100.0 * dbl(h.overflow) / n);
  }
  const double scale = y_axis(svg, left, right, top, bottom, max_share, p2s ? "share of points, %" : "share of segments, %");
  svg.text((left + right) / 2, bottom + 40, p2s ? "distance to the posed mesh, mm" : "relative length error, %",
           "middle", 12);
  if (drawn.empty()) {
    no_data(svg, (left + right) / 2, (top + bottom) / 2);
    return;
  }
  const Histogram& h0 = *first;
  const std::size_t slots = h0.counts.size() + 1;  // + overflow
  const double gap = 6;                              // between the last bin and the overflow slot
  const double bw = (right - left - gap) / static_cast<double>(slots);
  const auto slot_x = [&](std::size_t b) { return left + bw * dbl(b) + (b + 1 == slots ? gap : 0); };
  // x ticks at about 10 labelled bin edges
  const double range = h0.hi() - h0.lo;
  const double step = nice_step(range, 10);
  for (double v = h0.lo; v < h0.hi() - 1e-9; v += step) {  // hi itself: the overflow label
    const double x = left + (v - h0.lo) / h0.bin_width * bw;
    svg.line(x, bottom, x, bottom + 4, "stroke=\"#333\"");
    svg.text(x, bottom + 17, fmt(v, decimals_for(step)), "middle", 11);
  }
  svg.text(slot_x(slots - 1) + bw / 2, bottom + 17, "\u2265" + fmt(h0.hi(), decimals_for(step)), "middle", 11);
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    const PlotSeries& s = series[drawn[k]];
    const Histogram& h = hist(s);
    const double n = static_cast<double>(h.total());
    const char* c = colour(drawn[k]);
    const double sub = bw * 0.9 / dbl(drawn.size());  // series side by side within a bin
    for (std::size_t b = 0; b < slots; ++b) {
      const std::size_t count = b + 1 == slots ? h.overflow : h.counts[b];
      const double share = n > 0 ? 100.0 * dbl(count) / n : 0.0;
      const double len = share * scale;
      const double x = slot_x(b) + bw * 0.05 + sub * dbl(k);
      const std::string label = b + 1 == slots ? "overflow" : fmt(h.lo + dbl(b) * h.bin_width, 2);
      svg.bar(x, bottom - len, sub, len, c, s.name, label, share, "data-count=\"" + std::to_string(count) + "\"");
    }
    const double mean = p2s ? s.report.mean.p2s_mean_mm : s.report.mean.seg_rel_pct;
    entries[drawn[k]] = (s.name + " (" + (std::isfinite(mean) ? "mean " + fmt(mean, 2) + " " + unit + ", " : "") + "n = " + std::to_string(h.total()) + ", \u2265" + fmt(h.hi(), 0) + " " + unit + ": " +
                      fmt(n > 0 ? 100.0 * dbl(h.overflow) / n : 0.0, 1) + " %)");
  }
  legend(svg, right - 330, top + 4, entries);
}

}  // namespace

void PlotParams::validate() const {
  if (width < 320) throw std::invalid_argument("PlotParams: width " + std::to_string(width) + " < 320");
  if (height < 240) throw std::invalid_argument("PlotParams: height " + std::to_string(height) + " < 240");
  if (!(coverage_goal_pct >= 0 && coverage_goal_pct <= 100)) {
    throw std::invalid_argument("PlotParams: coverage_goal_pct " + fmt(coverage_goal_pct, 2) + " outside [0, 100]");
  }
}

std::string stage_ms_svg(const std::vector<PlotSeries>& series, const PlotParams& params) {
  params.validate();
  const int W = params.width, H = params.height;
  Svg svg(W, H);
  svg.text(W / 2.0, 26, "Mean time per stage and frame", "middle", 16, "font-weight=\"bold\"");
  std::vector<std::string> stages;
  double max = 0;
  for (const auto& st : known_stages()) {
    bool any = false;
    for (const auto& s : series) {
      const auto it = s.report.stage_ms.find(st);
      if (it != s.report.stage_ms.end() && std::isfinite(it->second)) {
        any = true;
        max = std::max(max, it->second);
      }
    }
    if (any) stages.push_back(st);
  }
  const double left = 80, right = W - 20.0, top = 50, bottom = H - 60.0;
  const double scale = y_axis(svg, left, right, top, bottom, max * 1.08, "time, ms");
  svg.text((left + right) / 2, bottom + 44, "pipeline stage", "middle", 12);
  if (stages.empty()) {
    no_data(svg, (left + right) / 2, (top + bottom) / 2);
    return svg.finish();
  }
  const double group = (right - left) / static_cast<double>(stages.size());
  const double bw = group * 0.8 / static_cast<double>(series.size());
  std::vector<std::string> entries;
  for (std::size_t g = 0; g < stages.size(); ++g) {
    const double gx = left + group * dbl(g) + group * 0.1;
    svg.text(left + group * (dbl(g) + 0.5), bottom + 20, stages[g], "middle", 12);
    for (std::size_t i = 0; i < series.size(); ++i) {
      const auto it = series[i].report.stage_ms.find(stages[g]);
      if (it == series[i].report.stage_ms.end() || !std::isfinite(it->second)) continue;
      const double len = it->second * scale;
      const double x = gx + bw * dbl(i);
      svg.bar(x, bottom - len, bw * 0.92, len, colour(i), series[i].name, stages[g], it->second);
      svg.text(x + bw * 0.46, bottom - len - 4, fmt(it->second, it->second < 10 ? 2 : 1), "middle", 11);
    }
  }
  for (const auto& s : series) entries.push_back(s.name);
  legend(svg, right - 200, top + 4, entries);
  return svg.finish();
}

std::string errors_svg(const std::vector<PlotSeries>& series, const PlotParams& params) {
  params.validate();
  // Two panels one above the other, each params.height * 0.75 high, so bins are wide enough for
  // the series side by side.
  const int W = params.width;
  const double ph = 0.75 * params.height;
  Svg svg(W, static_cast<int>(std::ceil(44 + 2 * ph)));
  svg.text(W / 2.0, 24, "Reconstruction error, all matched objects and frames", "middle", 16, "font-weight=\"bold\"");
  for (int i = 0; i < 2; ++i) {
    const double y0 = 44 + ph * i;
    histogram_panel(svg, series, i == 0, 80, W - 20.0, y0 + 30, y0 + ph - 52);
  }
  return svg.finish();
}

std::string coverage_svg(const std::vector<PlotSeries>& series, const PlotParams& params) {
  params.validate();
  // Rows: the union of objects by class id, then the Mean row.
  std::map<std::uint16_t, std::string> names;
  for (const auto& s : series) {
    for (const auto& o : s.report.objects) names.emplace(o.class_id, o.name);
  }
  const double bar_h = 14, row_gap = 10;
  const double row_h = bar_h * dbl(std::max<std::size_t>(series.size(), 1)) + row_gap;
  const std::size_t rows = names.empty() ? 0 : names.size() + 1;
  const double top = 50, left = 200, right = params.width - 60.0;
  const double bottom = top + std::max(row_h * dbl(rows), 120.0);
  const double legend_h = 18.0 * dbl(series.size());
  const int H = static_cast<int>(bottom + 50 + legend_h);
  Svg svg(params.width, H);
  svg.text(params.width / 2.0, 26, "Coverage of the visible ground-truth pixels per object", "middle", 16,
           "font-weight=\"bold\"");
  const double scale = (right - left) / 100.0;
  for (int v = 0; v <= 100; v += 10) {
    const double x = left + v * scale;
    svg.line(x, top, x, bottom, "stroke=\"#ddd\" stroke-width=\"1\"");
    svg.text(x, bottom + 16, std::to_string(v), "middle", 11);
  }
  svg.line(left, top, left, bottom, "stroke=\"#333\" stroke-width=\"1\"");
  svg.line(left, bottom, right, bottom, "stroke=\"#333\" stroke-width=\"1\"");
  svg.text((left + right) / 2, bottom + 34, "coverage, %", "middle", 12);
  if (rows == 0) {
    no_data(svg, (left + right) / 2, (top + bottom) / 2);
    return svg.finish();
  }
  std::size_t r = 0;
  const auto draw_row = [&](const std::string& label, const auto& value_of, bool bold) {
    const double y0 = top + row_gap / 2 + row_h * dbl(r++);
    svg.text(left - 8, y0 + (row_h - row_gap) / 2 + 4, label, "end", 12, bold ? "font-weight=\"bold\"" : "");
    for (std::size_t i = 0; i < series.size(); ++i) {
      const double v = value_of(series[i].report);
      if (!std::isfinite(v)) continue;
      svg.bar(left, y0 + bar_h * dbl(i), v * scale, bar_h - 2, colour(i), series[i].name, label, v);
      svg.text(left + v * scale + 4, y0 + bar_h * dbl(i) + bar_h - 4, fmt(v, 1), "start", 10);
    }
  };
  for (const auto& [cid, name] : names) {
    const std::uint16_t c = cid;
    draw_row(name, [c](const EvalReport& rep) {
      for (const auto& o : rep.objects) {
        if (o.class_id == c) return o.coverage_pct;
      }
      return kNaN;
    }, false);
  }
  draw_row("Mean", [](const EvalReport& rep) { return rep.mean.coverage_pct; }, true);
  const double gx = left + params.coverage_goal_pct * scale;
  svg.line(gx, top - 6, gx, bottom, "stroke=\"#d62728\" stroke-width=\"2\" stroke-dasharray=\"6 4\"");
  svg.text(gx, top - 10, "goal " + fmt(params.coverage_goal_pct, 0) + " %", "middle", 11, "fill=\"#d62728\"");
  std::vector<std::string> entries;
  for (const auto& s : series) entries.push_back(s.name);
  legend(svg, left, bottom + 44, entries);
  return svg.finish();
}

}  // namespace objrecon::eval
