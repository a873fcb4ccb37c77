// Instance-segmentation metrics of a reconstruction's masks (FID-instances.png) against the
// ground-truth label image: mask IoU, class accuracy, precision and recall of a one-to-one
// matching, and COCO-style mask AP.
//
// FID-instances.png holds the segmenter's masks as objrecon::reconstruct resolved them: where
// masks overlap the higher-scoring instance owns the pixel, and instances left with fewer than
// ReconstructParams::min_mask_pixels pixels are dropped. VJTR and BCC-Drop do not change them.
//
// Definitions (all GT objects are those given per frame; in YCB-Video an object is a class id of
// label.png, one instance per class and frame):
//  - matching: class-agnostic, one-to-one, greedy by decreasing mask IoU, pairs with IoU below
//    SegmentationParams::match_iou are never matched; the same rule as match_instances, which
//    gives EvalReport's per-object `iou` column;
//  - mean IoU of matched: mean IoU over the matched GT objects;
//  - mean IoU over all GT objects: the same sum over every GT object, a missed one counting 0
//    (the `iou` column's convention, but pooled over (frame, object) pairs instead of averaged
//    per object first; the two agree when every object is in every frame);
//  - class accuracy: share of the matched GT objects whose prediction has the GT class id;
//  - precision: share of the predicted instances that are matched; recall: share of the GT
//    objects that are matched;
//  - mask AP: see mask_ap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/eval/recon_reader.hpp"

namespace objrecon::eval {

/// Parameters of the segmentation metrics.
struct SegmentationParams {
  double match_iou = 0.5;   ///< One-to-one matching at mask IoU >= this, in (0, 1].
  double ap_iou = 0.5;      ///< AP true positives at mask IoU >= this (0.5 = AP50), in (0, 1].
  int recall_points = 101;  ///< Recall thresholds 0, 1/(n-1), ..., 1 of the interpolated precision (COCO: 101), >= 2.
  /// Throws std::invalid_argument naming the bad value.
  void validate() const;
};

/// One predicted instance of a frame.
struct PredictedMask {
  std::uint16_t id = 0;   ///< Instance id in the instance image.
  int class_id = 0;       ///< 0 = unknown (a class-agnostic segmenter).
  double score = 0;       ///< Confidence; 0 when FID.json has none.
  std::size_t area = 0;   ///< Pixels.
};

/// Mask overlaps of one frame: every predicted instance against every GT object.
struct FrameOverlaps {
  std::string frame_id;
  std::vector<std::uint16_t> gt_classes;   ///< GT objects (label value), ascending.
  std::vector<std::size_t> gt_area;        ///< Pixels of each GT object.
  std::vector<PredictedMask> predictions;  ///< Ascending id.
  std::vector<std::vector<double>> iou;    ///< iou[p][g]: mask IoU of predictions[p] and gt_classes[g].
};

/// Overlaps of the non-zero ids of `predicted` (the predictions: every id with at least one
/// pixel) with the GT objects `gt_classes` of `gt_label` (label value per pixel; duplicates are
/// merged, objects without pixels are kept and can never be matched). Class id and score come
/// from the `meta` entry of the same id; an id without one gets class 0 and score 0, and a
/// non-finite score counts as 0. Meta entries without pixels are not predictions.
/// Throws std::invalid_argument when the images differ in size or a GT class is 0.
[[nodiscard]] FrameOverlaps frame_overlaps(std::string frame_id, const LabelImage& predicted,
                                           const std::vector<ReconInstance>& meta, const LabelImage& gt_label,
                                           const std::vector<std::uint16_t>& gt_classes);

/// Counts of a matching, for a frame or pooled over frames. Rates are NaN where their
/// denominator is 0.
struct SegmentationCounts {
  std::size_t gt_objects = 0;
  std::size_t predictions = 0;
  std::size_t matched = 0;        ///< Matched pairs (= matched GT objects = matched predictions).
  std::size_t class_correct = 0;  ///< Matched pairs whose predicted class id is the GT class.
  double matched_iou_sum = 0;     ///< Sum of the IoU of the matched pairs.
  void add(const SegmentationCounts& other);
  [[nodiscard]] double mean_iou_matched() const;
  [[nodiscard]] double mean_iou_all() const;  ///< Missed GT objects count 0.
  [[nodiscard]] double class_accuracy() const;
  [[nodiscard]] double precision() const;
  [[nodiscard]] double recall() const;
};

/// The prediction assigned to one GT object.
struct GtMatch {
  std::uint16_t gt_class = 0;
  std::uint16_t pred_id = 0;  ///< 0 = missed.
  int pred_class = 0;         ///< Class id of that prediction; 0 when missed.
  double iou = 0;             ///< 0 when missed.
};

struct FrameSegmentation {
  std::string frame_id;
  SegmentationCounts counts;
  std::vector<GtMatch> objects;  ///< One per GT object, in FrameOverlaps::gt_classes order.
};

/// Class-agnostic one-to-one matching of one frame: pairs by decreasing IoU (ties: lower GT
/// class, then lower prediction id first), each GT object and prediction used once, pairs below
/// `match_iou` never. Throws std::invalid_argument unless match_iou is in (0, 1].
[[nodiscard]] FrameSegmentation match_frame(const FrameOverlaps& frame, double match_iou);

/// One ranked detection of AP.
struct RankedDetection {
  double score = 0;
  bool true_positive = false;
};

/// COCO's interpolated average precision of `detections` against `gt_count` GT objects: the
/// detections are ranked by decreasing score (ties keep the given order), precision and recall
/// are taken after each rank, precision is replaced by its maximum at that or any later rank,
/// and for each recall threshold r = i / (recall_points - 1) the precision at the first rank
/// whose recall is >= r is taken (0 when no rank reaches r); AP is their mean. NaN when
/// gt_count is 0. Throws std::invalid_argument when recall_points < 2 or more detections are
/// true positives than there are GT objects.
[[nodiscard]] double interpolated_ap(std::vector<RankedDetection> detections, std::size_t gt_count,
                                     int recall_points);

/// AP of one class (class-agnostic: class 0).
struct ClassAp {
  int class_id = 0;
  std::string name;                ///< Class name, when known.
  std::size_t gt_objects = 0;      ///< Over all frames.
  std::size_t detections = 0;      ///< Predictions that competed for this class.
  std::size_t true_positives = 0;
  double ap = 0;
};

struct ApResult {
  double ap = std::numeric_limits<double>::quiet_NaN();  ///< Mean of ClassAp::ap over `classes`; NaN when there is none.
  std::vector<ClassAp> classes;  ///< The classes that have GT objects, ascending class id.
};

/// Mask AP at mask IoU >= `iou` over the frames of a scene, COCO-style.
///  - class_aware: a prediction competes only for the GT objects of its own class id; AP is
///    computed per class that has GT objects and averaged over those classes (predictions of
///    classes without GT objects do not enter AP, as in COCO);
///  - otherwise: every prediction competes for every GT object, as one class (id 0).
/// Within a frame, predictions are taken in decreasing score (ties: lower id first) and each
/// takes the still unmatched GT object of highest IoU >= iou (ties: lower class id), if any:
/// a true positive, else a false positive. The detections of all frames are then ranked by
/// score (ties: earlier frame, then lower id) for interpolated_ap. No per-frame detection
/// limit. Throws std::invalid_argument for iou outside (0, 1] or recall_points < 2.
[[nodiscard]] ApResult mask_ap(const std::vector<FrameOverlaps>& frames, double iou, bool class_aware,
                               int recall_points);

/// All segmentation metrics of a scene.
struct SegmentationReport {
  SegmentationParams params;
  SegmentationCounts totals;              ///< Pooled over the frames.
  bool class_agnostic = true;             ///< No prediction has a class id > 0 (e.g. the geometric segmenter).
  ApResult ap;                            ///< Class-aware mask AP.
  ApResult ap_agnostic;                   ///< Class-agnostic mask AP.
  std::vector<FrameSegmentation> frames;  ///< Per frame, in the given order.

  /// A "## Segmentation" Markdown section: the totals, both APs and AP per class. Empty when no
  /// frame was evaluated.
  [[nodiscard]] std::string to_markdown() const;
};

/// Every metric above over `frames`. `class_names[c]` names class c in ClassAp::name (missing
/// entries stay empty). Throws std::invalid_argument for bad params.
[[nodiscard]] SegmentationReport evaluate_segmentation(const std::vector<FrameOverlaps>& frames,
                                                       const SegmentationParams& params,
                                                       const std::vector<std::string>& class_names = {});

}  // namespace objrecon::eval
