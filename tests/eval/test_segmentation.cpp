// Segmentation metrics: hand-computed label images and AP cases, and brute-force oracles
// (pairwise IoU by counting, match_instances, AP as the mean of max precision at recall >= r).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "objrecon/eval/metrics.hpp"
#include "objrecon/eval/report.hpp"
#include "objrecon/eval/segmentation.hpp"

namespace objrecon::eval {
namespace {

void fill(LabelImage& img, int u0, int v0, int u1, int v1, std::uint16_t value) {
  for (int v = v0; v < v1; ++v) {
    for (int u = u0; u < u1; ++u) img.at(u, v) = value;
  }
}

ReconInstance meta(std::uint16_t id, int class_id, double score) {
  ReconInstance r;
  r.id = id;
  r.class_id = class_id;
  r.score = score;
  return r;
}

/// 4x4 frame. GT: class 3 = columns 0-1 (8 px), class 7 = columns 2-3 of rows 2-3 (4 px), one
/// pixel of class 9 (not an object of the frame). Predictions: id 1 = columns 0-1 of rows 0-2
/// (6 px, class 3), id 2 = columns 2-3 of rows 1-3 (6 px, class 5: wrong), id 4 = columns 0-1 of
/// row 3 (2 px, no FID.json entry); FID.json also lists id 6, which has no pixel.
struct HandFrame {
  LabelImage gt{4, 4, 0};
  LabelImage pred{4, 4, 0};
  std::vector<ReconInstance> meta_list{meta(1, 3, 0.9), meta(2, 5, 0.8), meta(6, 3, 0.99)};
  HandFrame() {
    fill(gt, 0, 0, 2, 4, 3);
    fill(gt, 2, 2, 4, 4, 7);
    gt.at(3, 0) = 9;
    fill(pred, 0, 0, 2, 3, 1);
    fill(pred, 2, 1, 4, 4, 2);
    fill(pred, 0, 3, 2, 4, 4);
  }
  [[nodiscard]] FrameOverlaps overlaps() const { return frame_overlaps("f", pred, meta_list, gt, {7, 3, 3}); }
};

TEST(FrameOverlaps, HandComputedAreasIousClassesAndScores) {
  const FrameOverlaps o = HandFrame().overlaps();
  EXPECT_EQ(o.frame_id, "f");
  ASSERT_EQ(o.gt_classes, (std::vector<std::uint16_t>{3, 7}));  // sorted, duplicate merged
  EXPECT_EQ(o.gt_area, (std::vector<std::size_t>{8, 4}));
  ASSERT_EQ(o.predictions.size(), 3u);  // id 6 has no pixel
  EXPECT_EQ(o.predictions[0].id, 1);
  EXPECT_EQ(o.predictions[1].id, 2);
  EXPECT_EQ(o.predictions[2].id, 4);
  EXPECT_EQ(o.predictions[0].area, 6u);
  EXPECT_EQ(o.predictions[1].area, 6u);
  EXPECT_EQ(o.predictions[2].area, 2u);
  EXPECT_EQ(o.predictions[0].class_id, 3);
  EXPECT_EQ(o.predictions[1].class_id, 5);
  EXPECT_EQ(o.predictions[2].class_id, 0);  // no FID.json entry: class 0, score 0
  EXPECT_DOUBLE_EQ(o.predictions[0].score, 0.9);
  EXPECT_DOUBLE_EQ(o.predictions[2].score, 0.0);
  EXPECT_DOUBLE_EQ(o.iou[0][0], 6.0 / 8.0);  // 6 / (8 + 6 - 6)
  EXPECT_DOUBLE_EQ(o.iou[0][1], 0.0);
  EXPECT_DOUBLE_EQ(o.iou[1][0], 0.0);
  EXPECT_DOUBLE_EQ(o.iou[1][1], 4.0 / 6.0);  // 4 / (4 + 6 - 4)
  EXPECT_DOUBLE_EQ(o.iou[2][0], 2.0 / 8.0);
}

TEST(FrameOverlaps, RejectsSizeMismatchAndBackgroundClass) {
  const HandFrame h;
  EXPECT_THROW((void)frame_overlaps("f", LabelImage(3, 4, 0), {}, h.gt, {3}), std::invalid_argument);
  EXPECT_THROW((void)frame_overlaps("f", h.pred, {}, h.gt, {0, 3}), std::invalid_argument);
}

TEST(MatchFrame, HandComputedCountsAndRates) {
  const FrameOverlaps o = HandFrame().overlaps();
  const FrameSegmentation s = match_frame(o, 0.5);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].gt_class, 3);
  EXPECT_EQ(s.objects[0].pred_id, 1);
  EXPECT_EQ(s.objects[0].pred_class, 3);
  EXPECT_EQ(s.objects[1].pred_id, 2);
  EXPECT_EQ(s.objects[1].pred_class, 5);
  const SegmentationCounts& c = s.counts;
  EXPECT_EQ(c.gt_objects, 2u);
  EXPECT_EQ(c.predictions, 3u);
  EXPECT_EQ(c.matched, 2u);
  EXPECT_EQ(c.class_correct, 1u);
  EXPECT_DOUBLE_EQ(c.mean_iou_matched(), (0.75 + 4.0 / 6.0) / 2);
  EXPECT_DOUBLE_EQ(c.mean_iou_all(), (0.75 + 4.0 / 6.0) / 2);
  EXPECT_DOUBLE_EQ(c.class_accuracy(), 0.5);
  EXPECT_DOUBLE_EQ(c.precision(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c.recall(), 1.0);

  // At IoU >= 0.7 class 7 is missed: it counts 0 in the mean over all GT objects.
  const SegmentationCounts t = match_frame(o, 0.7).counts;
  EXPECT_EQ(t.matched, 1u);
  EXPECT_DOUBLE_EQ(t.mean_iou_matched(), 0.75);
  EXPECT_DOUBLE_EQ(t.mean_iou_all(), 0.375);
  EXPECT_DOUBLE_EQ(t.precision(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(t.recall(), 0.5);
  EXPECT_DOUBLE_EQ(t.class_accuracy(), 1.0);
  EXPECT_THROW((void)match_frame(o, 0.0), std::invalid_argument);
  EXPECT_THROW((void)match_frame(o, 1.5), std::invalid_argument);
}

TEST(MatchFrame, EmptyDenominatorsGiveNaN) {
  SegmentationCounts c;
  EXPECT_TRUE(std::isnan(c.mean_iou_matched()));
  EXPECT_TRUE(std::isnan(c.mean_iou_all()));
  EXPECT_TRUE(std::isnan(c.class_accuracy()));
  EXPECT_TRUE(std::isnan(c.precision()));
  EXPECT_TRUE(std::isnan(c.recall()));
}

/// Random rectangles: GT classes 1..5 and predictions 1..7, later rectangles overwrite.
LabelImage random_rects(std::mt19937& rng, int w, int h, int n, int max_id) {
  LabelImage img(w, h, 0);
  std::uniform_int_distribution<int> U(0, w - 1), V(0, h - 1), id(1, max_id);
  for (int i = 0; i < n; ++i) {
    const int u0 = U(rng), v0 = V(rng), u1 = U(rng) + 1, v1 = V(rng) + 1;
    fill(img, std::min(u0, u1 - 1), std::min(v0, v1 - 1), std::max(u0 + 1, u1), std::max(v0 + 1, v1),
         static_cast<std::uint16_t>(id(rng)));
  }
  return img;
}

TEST(FrameOverlaps, MatchesBruteForceCountsAndMatchInstances) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    SCOPED_TRACE(trial);
    const LabelImage gt = random_rects(rng, 23, 17, 5, 5);
    const LabelImage pred = random_rects(rng, 23, 17, 8, 7);
    const std::vector<std::uint16_t> classes{1, 2, 4, 5};  // 3 is not an object of the frame
    const FrameOverlaps o = frame_overlaps("r", pred, {}, gt, classes);
    for (std::size_t p = 0; p < o.predictions.size(); ++p) {
      for (std::size_t g = 0; g < o.gt_classes.size(); ++g) {
        std::size_t inter = 0, uni = 0;
        for (std::size_t i = 0; i < gt.size(); ++i) {
          const bool a = pred.data[i] == o.predictions[p].id, b = gt.data[i] == o.gt_classes[g];
          inter += a && b;
          uni += a || b;
        }
        EXPECT_DOUBLE_EQ(o.iou[p][g], static_cast<double>(inter) / static_cast<double>(uni));
      }
    }
    for (const double thr : {0.1, 0.3, 0.5}) {
      const FrameSegmentation s = match_frame(o, thr);
      const Matching m = match_instances(pred, gt, classes, thr);
      ASSERT_EQ(s.objects.size(), m.objects.size());
      std::size_t matched = 0;
      for (std::size_t g = 0; g < s.objects.size(); ++g) {
        EXPECT_EQ(s.objects[g].gt_class, m.objects[g].class_id);
        EXPECT_EQ(s.objects[g].pred_id, m.objects[g].pred_id);
        EXPECT_DOUBLE_EQ(s.objects[g].iou, m.objects[g].iou);
        matched += s.objects[g].pred_id != 0;
      }
      EXPECT_EQ(s.counts.predictions - matched, m.unmatched_predictions);
    }
  }
}

TEST(InterpolatedAp, ThreeGtFourDetectionsByHand) {
  // Ranked: TP, FP, TP, FP against 3 GT: precision 1, 1/2, 2/3, 1/2 at recall 1/3, 1/3, 2/3, 2/3;
  // interpolated 1, 2/3, 2/3, 1/2. Recall thresholds 0..0.33 (34) take 1, 0.34..0.66 (33) take
  // 2/3, 0.67..1 (34) take 0: AP = (34 + 22) / 101.
  const std::vector<RankedDetection> d{{0.6, false}, {0.9, true}, {0.7, true}, {0.8, false}};
  EXPECT_NEAR(interpolated_ap(d, 3, 101), 56.0 / 101.0, 1e-12);
  // 11-point variant: r = 0, 0.1, .., 1: 0-0.3 -> 1 (4), 0.4-0.6 -> 2/3 (3), 0.7-1 -> 0.
  EXPECT_NEAR(interpolated_ap(d, 3, 11), 6.0 / 11.0, 1e-12);
}

TEST(InterpolatedAp, EdgeCases) {
  EXPECT_TRUE(std::isnan(interpolated_ap({}, 0, 101)));
  EXPECT_EQ(interpolated_ap({}, 4, 101), 0.0);
  EXPECT_EQ(interpolated_ap({{1.0, false}}, 4, 101), 0.0);
  EXPECT_DOUBLE_EQ(interpolated_ap({{0.2, true}, {0.5, true}}, 2, 101), 1.0);
  // A false positive ranked last does not lower AP; ranked first, it halves the precision.
  EXPECT_DOUBLE_EQ(interpolated_ap({{0.9, true}, {0.1, false}}, 1, 101), 1.0);
  EXPECT_DOUBLE_EQ(interpolated_ap({{0.1, true}, {0.9, false}}, 1, 101), 0.5);
  // Equal scores keep the given order.
  EXPECT_DOUBLE_EQ(interpolated_ap({{0.5, false}, {0.5, true}}, 1, 101), 0.5);
  EXPECT_THROW((void)interpolated_ap({{1.0, true}, {0.5, true}}, 1, 101), std::invalid_argument);
  EXPECT_THROW((void)interpolated_ap({}, 1, 1), std::invalid_argument);
}

TEST(InterpolatedAp, MatchesMeanOfMaxPrecisionAtRecallOracle) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = rng() % 12, gt = 1 + rng() % 8;
    std::vector<RankedDetection> d;
    std::size_t tps = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const bool tp = tps < gt && rng() % 2 == 0;
      tps += tp;
      d.push_back({static_cast<double>(rng() % 1000) / 1000.0 + static_cast<double>(i) * 1e-6, tp});
    }
    auto sorted = d;
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
    double sum = 0;
    for (int r = 0; r <= 100; ++r) {
      double best = 0;  // max precision over the ranks whose recall reaches r / 100
      std::size_t tp = 0;
      for (std::size_t k = 0; k < sorted.size(); ++k) {
        tp += sorted[k].true_positive;
        if (static_cast<double>(tp) / static_cast<double>(gt) >= r / 100.0) {
          best = std::max(best, static_cast<double>(tp) / static_cast<double>(k + 1));
        }
      }
      sum += best;
    }
    EXPECT_NEAR(interpolated_ap(d, gt, 101), sum / 101, 1e-12) << "trial " << trial;
  }
}

/// Detections given directly as overlaps. Frames A, B, C each hold class 1; A also class 2.
/// Class 1: A#1 (0.9, IoU 0.8) TP, A#2 (0.8, IoU 0.6, the object is taken) FP, B#1 (0.7, IoU
/// 0.55) TP, C#1 (0.6, IoU 0.45) FP. Class 2: A#3 (0.95, IoU 0.9) TP. A#4 is class 7 (no GT
/// object of that class) with score 0.99 and IoU 0.7 with class 2.
std::vector<FrameOverlaps> hand_ap_frames() {
  FrameOverlaps a, b, c;
  a.frame_id = "A", b.frame_id = "B", c.frame_id = "C";
  a.gt_classes = {1, 2};
  b.gt_classes = c.gt_classes = {1};
  a.predictions = {{1, 1, 0.9, 10}, {2, 1, 0.8, 10}, {3, 2, 0.95, 10}, {4, 7, 0.99, 10}};
  a.iou = {{0.8, 0.0}, {0.6, 0.0}, {0.0, 0.9}, {0.0, 0.7}};
  b.predictions = {{1, 1, 0.7, 10}};
  b.iou = {{0.55}};
  c.predictions = {{1, 1, 0.6, 10}};
  c.iou = {{0.45}};
  for (FrameOverlaps* f : {&a, &b, &c}) f->gt_area.assign(f->gt_classes.size(), 10);
  return {a, b, c};
}

TEST(MaskAp, ClassAwareByHand) {
  const ApResult r = mask_ap(hand_ap_frames(), 0.5, true, 101);
  ASSERT_EQ(r.classes.size(), 2u);  // class 7 has no GT object: not in AP
  EXPECT_EQ(r.classes[0].class_id, 1);
  EXPECT_EQ(r.classes[0].gt_objects, 3u);
  EXPECT_EQ(r.classes[0].detections, 4u);
  EXPECT_EQ(r.classes[0].true_positives, 2u);
  EXPECT_NEAR(r.classes[0].ap, 56.0 / 101.0, 1e-12);  // the ranking of ThreeGtFourDetectionsByHand
  EXPECT_EQ(r.classes[1].class_id, 2);
  EXPECT_EQ(r.classes[1].true_positives, 1u);
  EXPECT_DOUBLE_EQ(r.classes[1].ap, 1.0);
  EXPECT_NEAR(r.ap, (56.0 / 101.0 + 1.0) / 2, 1e-12);
  // At IoU >= 0.56 B#1 becomes a false positive: TP, FP, FP, FP against 3 -> (0..0.33) x 1.
  EXPECT_NEAR(mask_ap(hand_ap_frames(), 0.56, true, 101).classes[0].ap, 34.0 / 101.0, 1e-12);
}

TEST(MaskAp, ClassAgnosticByHand) {
  // All 6 predictions compete for 4 GT objects. A in score order: #4 takes class 2 (TP), #3 finds
  // it taken (FP), #1 TP, #2 FP; then B#1 TP, C#1 FP. Ranked TP FP TP FP TP FP: precision
  // 1, 1/2, 2/3, 1/2, 3/5, 1/2 at recall 1/4, 1/4, 1/2, 1/2, 3/4, 3/4, interpolated 1, 2/3, 2/3,
  // 3/5, 3/5, 1/2: thresholds 0..0.25 (26) -> 1, 0.26..0.5 (25) -> 2/3, 0.51..0.75 (25) -> 3/5.
  const ApResult r = mask_ap(hand_ap_frames(), 0.5, false, 101);
  ASSERT_EQ(r.classes.size(), 1u);
  EXPECT_EQ(r.classes[0].class_id, 0);
  EXPECT_EQ(r.classes[0].gt_objects, 4u);
  EXPECT_EQ(r.classes[0].detections, 6u);
  EXPECT_EQ(r.classes[0].true_positives, 3u);
  EXPECT_NEAR(r.ap, (26.0 + 25.0 * 2.0 / 3.0 + 25.0 * 0.6) / 101.0, 1e-12);
  EXPECT_THROW((void)mask_ap({}, 0.0, false, 101), std::invalid_argument);
  EXPECT_TRUE(std::isnan(mask_ap({}, 0.5, false, 101).ap));
}

TEST(EvaluateSegmentation, TotalsApsNamesAndReports) {
  std::vector<FrameOverlaps> frames = hand_ap_frames();
  frames.push_back(HandFrame().overlaps());
  SegmentationParams p;
  const SegmentationReport r = evaluate_segmentation(frames, p, {"", "one", "two", "three"});
  ASSERT_EQ(r.frames.size(), 4u);
  // Matched: A (class 1 by #1 at 0.8, class 2 by #3 at 0.9), B (0.55), C none, hand frame 2.
  EXPECT_EQ(r.totals.gt_objects, 2u + 1u + 1u + 2u);
  EXPECT_EQ(r.totals.predictions, 4u + 1u + 1u + 3u);
  EXPECT_EQ(r.totals.matched, 2u + 1u + 0u + 2u);
  EXPECT_EQ(r.totals.class_correct, 2u + 1u + 0u + 1u);
  const double sum = 0.8 + 0.9 + 0.55 + 0.75 + 4.0 / 6.0;
  EXPECT_NEAR(r.totals.mean_iou_matched(), sum / 5, 1e-12);
  EXPECT_NEAR(r.totals.mean_iou_all(), sum / 6, 1e-12);
  EXPECT_DOUBLE_EQ(r.totals.class_accuracy(), 4.0 / 5.0);
  EXPECT_DOUBLE_EQ(r.totals.precision(), 5.0 / 9.0);
  EXPECT_DOUBLE_EQ(r.totals.recall(), 5.0 / 6.0);
  EXPECT_FALSE(r.class_agnostic);
  ASSERT_EQ(r.ap.classes.size(), 4u);  // 1, 2, 3, 7
  EXPECT_EQ(r.ap.classes[0].name, "one");
  EXPECT_EQ(r.ap.classes[2].name, "three");
  EXPECT_EQ(r.ap.classes[3].name, "");  // no name for class 7
  EXPECT_EQ(r.ap_agnostic.classes.size(), 1u);

  const std::string md = r.to_markdown();
  EXPECT_NE(md.find("## Segmentation"), std::string::npos);
  EXPECT_NE(md.find("mask AP50, class-agnostic"), std::string::npos);
  EXPECT_NE(md.find("| one | 3 | 4 | 2 | 0.554 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("Class-agnostic segmenter"), std::string::npos);
  EXPECT_EQ(SegmentationReport{}.to_markdown(), "");

  EvalReport er;
  er.segmentation = r;
  const auto j = nlohmann::json::parse(er.to_json());
  const auto& s = j.at("segmentation");
  EXPECT_EQ(s.at("matched"), 5);
  EXPECT_NEAR(s.at("precision").get<double>(), 5.0 / 9.0, 1e-12);
  EXPECT_NEAR(s.at("mask_ap").get<double>(), r.ap.ap, 1e-12);
  EXPECT_EQ(s.at("ap_classes").size(), 4u);
  EXPECT_EQ(s.at("frames").size(), 4u);
  EXPECT_TRUE(s.at("frames")[2].at("mean_iou_matched").is_null());  // frame C: nothing matched
  EXPECT_EQ(s.at("frames")[3].at("objects")[1].at("pred_class_id"), 5);
  EXPECT_NE(er.to_markdown().find("## Segmentation"), std::string::npos);
}

TEST(EvaluateSegmentation, ClassAgnosticSegmenterAndParams) {
  std::vector<FrameOverlaps> frames = hand_ap_frames();
  for (auto& f : frames) {
    for (auto& p : f.predictions) p.class_id = 0;
  }
  const SegmentationReport r = evaluate_segmentation(frames, SegmentationParams{});
  EXPECT_TRUE(r.class_agnostic);
  EXPECT_EQ(r.totals.class_correct, 0u);
  EXPECT_DOUBLE_EQ(r.ap.ap, 0.0);  // no prediction has a GT class
  EXPECT_GT(r.ap_agnostic.ap, 0.5);
  const std::string md = r.to_markdown();
  EXPECT_NE(md.find("Class-agnostic segmenter"), std::string::npos);
  EXPECT_EQ(md.find("| Class |"), std::string::npos);  // every class AP is 0
  SegmentationParams bad;
  bad.recall_points = 1;
  EXPECT_THROW((void)evaluate_segmentation(frames, bad), std::invalid_argument);
  bad = {};
  bad.ap_iou = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.match_iou = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::eval
