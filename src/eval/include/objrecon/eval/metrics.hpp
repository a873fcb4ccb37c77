// Per-frame reconstruction metrics against ground truth: instance matching by mask IoU, the
// segment-length error of Eq. (15)-(16), point-to-surface distance and pixel coverage.
#pragma once

#include <cstdint>
#include <vector>

#include "objrecon/core/mesh_distance.hpp"
#include "objrecon/core/types.hpp"

namespace objrecon::eval {

/// Parameters of the evaluation. Units are given per field.
struct EvalParams {
  int pairs = 24;                    ///< J of Eq. (15): segments per object and frame (>= 12, as in the paper).
  std::uint64_t seed = 1;            ///< Seed of the segment sampling.
  double contour_band_px = 3.0;      ///< Segment end points lie within this distance of the contour, pixels.
  double min_gt_length_m = 0.02;     ///< Segments whose ground-truth length is shorter are skipped, metres.
  int max_tries_per_pair = 50;       ///< Sampling gives up after pairs x this many draws (>= 1).
  double match_iou = 0.5;            ///< A prediction matches a GT object at mask IoU >= this, in (0, 1].
  double coverage_radius_px = 2.0;   ///< A GT pixel is covered within this distance of an output pixel, pixels.
  double far_threshold_m = 0.010;    ///< Points further than this from the surface count as "far", metres.
  int threads = 1;                   ///< Threads for the point-to-surface queries (>= 1).
  /// Throws std::invalid_argument naming the bad value.
  void validate() const;
};

/// The prediction assigned to one GT object.
struct Match {
  std::uint16_t class_id = 0;  ///< GT object (class id; one instance per class in YCB-Video).
  std::uint16_t pred_id = 0;   ///< Predicted instance id; 0 = unmatched.
  double iou = 0;              ///< Mask IoU with that prediction; 0 when unmatched.
};

struct Matching {
  std::vector<Match> objects;             ///< One entry per GT object, in the order given.
  std::size_t unmatched_predictions = 0;  ///< Predicted instances (non-empty) left without a GT object.
};

/// Greedy one-to-one matching by decreasing mask IoU between the instances of `predicted`
/// (instance id per pixel) and the GT objects `gt_classes` of `gt_label` (class id per pixel);
/// pairs below `min_iou` are never matched. Class ids of the predictions are not used.
/// Throws std::invalid_argument when the images differ in size.
[[nodiscard]] Matching match_instances(const LabelImage& predicted, const LabelImage& gt_label,
                                       const std::vector<std::uint16_t>& gt_classes, double min_iou);

/// Per-segment errors of Eq. (15): e_j = |L_rec - L_gt| / L_gt.
struct SegmentErrors {
  std::vector<double> abs_m;     ///< |L_rec - L_gt| per segment, metres.
  std::vector<double> rel;       ///< e_j per segment (a fraction, not %).
  std::size_t candidates = 0;    ///< Output points eligible as segment ends.
};

/// Samples up to params.pairs distinct pairs (deterministic for a seed) among the `points` whose
/// pixel is in `band` and whose GT owner is `class_id`; pairs whose GT length is below
/// params.min_gt_length_m are skipped. L_gt joins backproject(K, u, v, gt_depth) of the two
/// pixels, L_rec the two output points. Throws std::invalid_argument on size mismatches.
[[nodiscard]] SegmentErrors segment_length_errors(const std::vector<ObjectPoint>& points, const MaskImage& band,
                                                  const DepthImage& gt_depth, const LabelImage& gt_owner,
                                                  std::uint16_t class_id, const Intrinsics& K,
                                                  const EvalParams& params, std::uint64_t seed);

/// Distance (metres) of every point to the surface `object_mesh` (built in the object frame)
/// posed by T_cam_obj.
[[nodiscard]] std::vector<double> point_to_surface(const std::vector<ObjectPoint>& points,
                                                   const MeshDistance& object_mesh,
                                                   const Eigen::Isometry3d& T_cam_obj);

struct Coverage {
  std::size_t visible = 0;  ///< GT pixels owned by the object.
  std::size_t covered = 0;  ///< Of those, the ones within the radius of an output pixel.
  [[nodiscard]] double ratio() const { return visible ? static_cast<double>(covered) / static_cast<double>(visible) : 0.0; }
};

/// Coverage of the object's visible GT pixels (gt_owner == class_id) by the output pixels of
/// `points`, within `radius_px` (Euclidean). Points outside the image are ignored.
[[nodiscard]] Coverage coverage(const std::vector<ObjectPoint>& points, const LabelImage& gt_owner,
                                std::uint16_t class_id, double radius_px);

/// Fixed-width histogram: bin i counts values in [lo + i*bin_width, lo + (i+1)*bin_width);
/// values >= hi() (including +inf) go to `overflow`, values < lo to `underflow`, NaN is ignored.
struct Histogram {
  double lo = 0;                     ///< Lower edge of bin 0, in the unit of the values.
  double bin_width = 1;              ///< > 0, same unit.
  std::vector<std::size_t> counts;   ///< One count per bin.
  std::size_t overflow = 0;
  std::size_t underflow = 0;
  Histogram() = default;
  /// Throws std::invalid_argument unless bin_width > 0, bins >= 1 and lo is finite.
  Histogram(double lo, double bin_width, std::size_t bins);
  void add(double value);
  void add(const Histogram& other);  ///< Throws std::invalid_argument when the bins differ.
  [[nodiscard]] double hi() const { return lo + bin_width * static_cast<double>(counts.size()); }
  [[nodiscard]] std::size_t total() const;  ///< All counted values: bins, overflow and underflow.
};

/// Summary statistics of a sample; every field is NaN for an empty sample.
struct Summary {
  double mean = 0, median = 0, p95 = 0;
};
/// Mean, median and 95th percentile (linear interpolation between order statistics).
[[nodiscard]] Summary summarize(std::vector<double> values);

}  // namespace objrecon::eval
