// The result of an evaluation: per-object rows in the form of the paper's Table 4, their means,
// and per-frame detail; rendered as Markdown or JSON.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "objrecon/eval/metrics.hpp"
#include "objrecon/eval/segmentation.hpp"

namespace objrecon::eval {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One GT object (class) over all evaluated frames. NaN = not defined (e.g. never matched).
struct ObjectRow {
  std::uint16_t class_id = 0;
  std::string name;             ///< Class name, or "Mean" for EvalReport::mean.
  std::size_t frames = 0;       ///< Frames in which the object is in label.png.
  std::size_t matched = 0;      ///< Of those, frames with a matched prediction.
  double w = kNaN;              ///< Mean "w" (= m of Table 4) of the matched predictions.
  double k = kNaN;              ///< Mean "k" of the matched predictions.
  std::size_t pairs = 0;        ///< Segments measured, all frames together.
  double seg_abs_mm = kNaN;     ///< Mean |L_rec - L_gt| over those segments, mm.
  double seg_rel_pct = kNaN;    ///< Mean e_j of Eq. (15), %.
  std::size_t points = 0;       ///< Output points of the matched predictions.
  double p2s_mean_mm = kNaN;    ///< Point-to-surface distance of those points, mm.
  double p2s_median_mm = kNaN;
  double p2s_p95_mm = kNaN;
  double p2s_max_mm = kNaN;     ///< Largest distance of those points, mm (Mean row: the largest over objects).
  double far_pct = kNaN;        ///< Share of points further than EvalParams::far_threshold_m, %.
  double coverage_pct = kNaN;   ///< Covered / visible GT pixels over all frames (unmatched: 0 covered), %.
  double iou = kNaN;            ///< Mean mask IoU over the object's frames (unmatched: 0).
  std::map<std::string, double> stage_ms;  ///< Mean stage times over the matched frames, ms.
};

/// One GT object in one frame.
struct FrameObjectRow {
  std::string frame_id;
  std::uint16_t class_id = 0;
  std::uint16_t pred_id = 0;  ///< 0 = unmatched.
  double iou = 0;
  std::size_t pairs = 0;
  double seg_abs_mm = kNaN;
  double seg_rel_pct = kNaN;
  std::size_t points = 0;
  double p2s_mean_mm = kNaN;
  double coverage_pct = 0;
};

struct EvalReport {
  std::string scene;                    ///< Scene path as given.
  std::string recon;                    ///< Reconstruction folder as given.
  EvalParams params;
  std::size_t frames_evaluated = 0;
  std::size_t frames_without_recon = 0;  ///< Scene frames the folder has no FID.json for.
  std::size_t unmatched_predictions = 0;  ///< Over all frames.
  std::vector<ObjectRow> objects;         ///< By class id.
  ObjectRow mean;                         ///< Mean over `objects` of each metric; counts are sums.
  std::vector<FrameObjectRow> per_frame;
  std::map<std::string, double> stage_ms;  ///< Mean FID.json "stage_ms" over frames, ms.
  /// Point-to-surface distance of every point of the matched predictions, mm (0-20 mm, 0.5 mm bins).
  Histogram p2s_hist_mm{0.0, 0.5, 40};
  /// e_j of Eq. (15) of every measured segment, % (0-30 %, 1 % bins).
  Histogram seg_rel_hist_pct{0.0, 1.0, 30};
  /// Instance-segmentation metrics of the predicted masks (segmentation.hpp), matched at
  /// EvalParams::match_iou.
  SegmentationReport segmentation;

  /// Table in the form of Table 4, one row per object and a Mean row, then a summary line.
  /// Stage times shown: segment, vjtr and bcc_drop (all stages are in to_json). Then the
  /// "Segmentation" section (SegmentationReport::to_markdown), when there is one.
  [[nodiscard]] std::string to_markdown() const;
  /// Everything above as a JSON document (NaN -> null).
  [[nodiscard]] std::string to_json() const;
};

}  // namespace objrecon::eval
