// Plots of evaluation reports as self-contained SVG text: stage times, error histograms and
// coverage per object. Several reports of the same scene (e.g. raw / VJTR / VJTR + BCC-Drop) are
// drawn as series side by side with a legend.
//
// Every data bar is a <rect class="bar" data-series=".." data-label=".." data-value=".."> whose
// length is proportional to its value on a linear axis starting at 0.
#pragma once

#include <string>
#include <vector>

#include "objrecon/eval/report.hpp"

namespace objrecon::eval {

/// One reconstruction drawn as a series; `name` appears in the legend.
struct PlotSeries {
  std::string name;
  EvalReport report;
};

struct PlotParams {
  int width = 960;             ///< Picture width, SVG user units (= pixels), >= 320.
  int height = 480;            ///< Picture height for stage and error plots, >= 240 (coverage grows with objects).
  double coverage_goal_pct = 95.0;  ///< Goal line of the coverage plot, %, in [0, 100].
  /// Throws std::invalid_argument naming the bad value.
  void validate() const;
};

/// Mean time per stage (read, segment, vjtr, bcc_drop, write; EvalReport::stage_ms), ms, one bar
/// per stage and series, each labelled with its value. Stages no series has are left out.
[[nodiscard]] std::string stage_ms_svg(const std::vector<PlotSeries>& series, const PlotParams& params = {});

/// Two histograms side by side: point-to-surface error (EvalReport::p2s_hist_mm) and relative
/// segment-length error (EvalReport::seg_rel_hist_pct), as share of the series' samples per bin
/// (%), with the overflow bin last. Series are overlaid; one bar per bin and series.
[[nodiscard]] std::string errors_svg(const std::vector<PlotSeries>& series, const PlotParams& params = {});

/// Coverage per object and the Mean row (ObjectRow::coverage_pct), horizontal bars, %, with the
/// goal line at params.coverage_goal_pct. Objects are the union over the series, by class id.
[[nodiscard]] std::string coverage_svg(const std::vector<PlotSeries>& series, const PlotParams& params = {});

}  // namespace objrecon::eval
