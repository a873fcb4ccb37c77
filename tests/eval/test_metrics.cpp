// Metric kernels on synthetic scenes rendered with the core rasteriser: exact points give zero
// error, known perturbations give known errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "eval/mesh_fixtures.hpp"
#include "objrecon/core/camera.hpp"
#include "objrecon/core/rasterizer.hpp"
#include "objrecon/eval/distance_transform.hpp"
#include "objrecon/eval/metrics.hpp"

namespace objrecon::eval {
namespace {

constexpr int kW = 320, kH = 240;
constexpr std::uint16_t kBox = 3, kOther = 4;

/// Two boxes: a tilted 20 cm box (class 3) and a second box (class 4) partly in front of it.
struct Scene {
  Intrinsics K = testing::skewed_intrinsics();
  TriangleMesh box = testing::box_mesh(0.2, 0.2, 0.2);
  TriangleMesh small = testing::box_mesh(0.08, 0.08, 0.08);
  Eigen::Isometry3d T_box = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_small = Eigen::Isometry3d::Identity();
  RenderResult gt;
  Scene() {
    T_box.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
    T_box.translation() = Eigen::Vector3d(0.01, -0.01, 0.8);
    T_small.translation() = Eigen::Vector3d(0.09, 0.06, 0.6);
    RasterParams p;
    p.width = kW;
    p.height = kH;
    gt = render({{&box, T_box, kBox}, {&small, T_small, kOther}}, K, p);
  }
  /// Exact surface points of every pixel the GT owner gives to `id`, labelled instance `inst`.
  [[nodiscard]] std::vector<ObjectPoint> points_of(std::uint16_t id, std::uint16_t inst) const {
    std::vector<ObjectPoint> pts;
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        if (gt.owner.at(u, v) != id) continue;
        ObjectPoint p;
        p.p = backproject(K, u, v, gt.depth.at(u, v)).cast<float>();
        p.u = static_cast<std::uint16_t>(u);
        p.v = static_cast<std::uint16_t>(v);
        p.instance = inst;
        pts.push_back(p);
      }
    }
    return pts;
  }
  [[nodiscard]] MaskImage mask_of(std::uint16_t id) const {
    MaskImage m(kW, kH, 0);
    for (std::size_t i = 0; i < m.size(); ++i) m.data[i] = gt.owner.data[i] == id;
    return m;
  }
};

class Metrics : public ::testing::Test {
 protected:
  Scene s;
  EvalParams params;
  [[nodiscard]] SegmentErrors seg(const std::vector<ObjectPoint>& pts, std::uint64_t seed = 9) const {
    return segment_length_errors(pts, contour_band(s.mask_of(kBox), params.contour_band_px), s.gt.depth, s.gt.owner,
                                 kBox, s.K, params, seed);
  }
};

TEST_F(Metrics, ExactPointsHaveZeroSegmentError) {
  const auto pts = s.points_of(kBox, 1);
  ASSERT_GT(pts.size(), 3000u);
  const SegmentErrors e = seg(pts);
  ASSERT_EQ(e.rel.size(), 24u);
  ASSERT_EQ(e.abs_m.size(), 24u);
  EXPECT_GT(e.candidates, 100u);
  EXPECT_LT(e.candidates, pts.size() / 2);  // only the contour band
  for (std::size_t j = 0; j < e.rel.size(); ++j) {
    EXPECT_LT(e.rel[j], 1e-5);
    EXPECT_LT(e.abs_m[j], 2e-6);
  }
}

TEST_F(Metrics, UniformScaleGivesThatRelativeErrorAndTranslationNone) {
  auto scaled = s.points_of(kBox, 1);
  auto moved = scaled;
  for (auto& p : scaled) p.p *= 1.03f;
  for (auto& p : moved) p.p += Eigen::Vector3f(0.05f, -0.02f, 0.1f);
  const SegmentErrors e = seg(scaled);
  ASSERT_EQ(e.rel.size(), 24u);
  for (std::size_t j = 0; j < e.rel.size(); ++j) {
    EXPECT_NEAR(e.rel[j], 0.03, 1e-5);
    const double l_gt = e.abs_m[j] / e.rel[j];  // |L_rec - L_gt| = 0.03 L_gt
    EXPECT_GE(l_gt, params.min_gt_length_m - 1e-9);
    EXPECT_LE(l_gt, 0.2 * std::sqrt(3.0) + 1e-6);  // the box diagonal
  }
  for (double r : seg(moved).rel) EXPECT_LT(r, 1e-5);
}

TEST_F(Metrics, OnlyPointsOwnedByTheObjectInTheBandAreSegmentEnds) {
  // Points of the other box (occluder) join the instance with a gross error: they must be ignored.
  auto pts = s.points_of(kBox, 1);
  for (auto p : s.points_of(kOther, 1)) {
    p.p *= 2.0f;
    pts.push_back(p);
  }
  // So must points of the box far from the contour.
  const MaskImage band = contour_band(s.mask_of(kBox), params.contour_band_px);
  for (auto& p : pts) {
    if (!band.at(p.u, p.v)) p.p *= 5.0f;
  }
  const SegmentErrors e = seg(pts);
  ASSERT_EQ(e.rel.size(), 24u);
  for (double r : e.rel) EXPECT_LT(r, 1e-5);
}

TEST_F(Metrics, SegmentsShorterThanTheMinimumAreSkippedAndSeedsAreDeterministic) {
  const auto pts = s.points_of(kBox, 1);
  auto scaled = pts;
  for (auto& p : scaled) p.p *= 1.1f;
  EXPECT_EQ(seg(scaled, 4).abs_m, seg(scaled, 4).abs_m);
  EXPECT_NE(seg(scaled, 4).abs_m, seg(scaled, 5).abs_m);
  params.min_gt_length_m = 0.4;  // longer than the box diagonal (0.346 m)
  EXPECT_TRUE(seg(pts).rel.empty());
  EXPECT_TRUE(seg({}).rel.empty());
}

TEST_F(Metrics, PointToSurfaceIsZeroOnTheSurfaceAndTheOffsetAlongTheNormal) {
  const MeshDistance md(s.box);
  auto pts = s.points_of(kBox, 1);
  for (double d : point_to_surface(pts, md, s.T_box)) ASSERT_LT(d, 2e-6);
  // Outward along the face normal of a convex body: the distance is exactly the offset.
  for (auto& p : pts) {
    const Eigen::Vector3f n = s.gt.normal.at(p.u, p.v);
    p.p += 0.004f * n;
  }
  for (double d : point_to_surface(pts, md, s.T_box)) ASSERT_NEAR(d, 0.004, 2e-6);
}

TEST_F(Metrics, CoverageOfDenseSparseAndHalfOutputs) {
  const auto pts = s.points_of(kBox, 1);
  const Coverage full = coverage(pts, s.gt.owner, kBox, 2.0);
  EXPECT_EQ(full.visible, pts.size());
  EXPECT_EQ(full.covered, full.visible);
  std::vector<ObjectPoint> sparse, left;
  int umin = kW, umax = 0;
  for (const auto& p : pts) {
    umin = std::min<int>(umin, p.u);
    umax = std::max<int>(umax, p.u);
  }
  const int umid = (umin + umax) / 2;
  for (const auto& p : pts) {
    if (p.u % 2 == 0 && p.v % 2 == 0) sparse.push_back(p);
    if (p.u < umid) left.push_back(p);
  }
  EXPECT_EQ(coverage(sparse, s.gt.owner, kBox, 2.0).covered, full.visible);  // every pixel within sqrt(2)
  // Brute force: a visible pixel is covered when some output pixel is within 2 px.
  std::size_t want = 0;
  for (const auto& q : pts) {
    bool hit = false;
    for (const auto& p : left) hit = hit || std::hypot(p.u - q.u, p.v - q.v) <= 2.0;
    want += hit;
  }
  const Coverage half = coverage(left, s.gt.owner, kBox, 2.0);
  EXPECT_EQ(half.covered, want);
  EXPECT_LT(half.ratio(), 0.8);
  EXPECT_EQ(coverage({}, s.gt.owner, kBox, 2.0).covered, 0u);
}

TEST(Matching, GreedyOneToOneByIoUAndPredictionClassIgnored) {
  LabelImage gt(40, 20, 0), pred(40, 20, 0);
  auto fill = [](LabelImage& im, int u0, int u1, int v0, int v1, std::uint16_t id) {
    for (int v = v0; v < v1; ++v) {
      for (int u = u0; u < u1; ++u) im.at(u, v) = id;
    }
  };
  fill(gt, 0, 10, 0, 10, 5);    // GT class 5: 100 px
  fill(gt, 20, 30, 0, 10, 7);   // GT class 7: 100 px
  fill(gt, 0, 5, 15, 20, 9);    // GT class 9 (not requested)
  fill(pred, 0, 10, 0, 8, 2);   // IoU 0.8 with class 5
  fill(pred, 20, 25, 0, 10, 1); // IoU 0.5 with class 7 (exactly the threshold)
  fill(pred, 25, 40, 0, 10, 3); // IoU 50 / 200 with class 7
  fill(pred, 0, 5, 15, 20, 4);  // on class 9, which is not a GT object here
  const Matching m = match_instances(pred, gt, {5, 7}, 0.5);
  ASSERT_EQ(m.objects.size(), 2u);
  EXPECT_EQ(m.objects[0].class_id, 5);
  EXPECT_EQ(m.objects[0].pred_id, 2);
  EXPECT_NEAR(m.objects[0].iou, 0.8, 1e-12);
  EXPECT_EQ(m.objects[1].pred_id, 1);
  EXPECT_NEAR(m.objects[1].iou, 0.5, 1e-12);
  EXPECT_EQ(m.unmatched_predictions, 2u);  // 3 and 4
  const Matching strict = match_instances(pred, gt, {5, 7}, 0.9);
  EXPECT_EQ(strict.objects[0].pred_id, 0);
  EXPECT_EQ(strict.objects[0].iou, 0.0);
  EXPECT_EQ(strict.unmatched_predictions, 4u);
  // One prediction covering both objects (IoU 1/3 with each) matches only one of them.
  LabelImage both(40, 20, 0);
  fill(both, 0, 30, 0, 10, 1);
  const Matching one = match_instances(both, gt, {5, 7}, 0.3);
  EXPECT_EQ(one.objects[0].pred_id, 1);  // ties go to the lower class id
  EXPECT_NEAR(one.objects[0].iou, 1.0 / 3.0, 1e-12);
  EXPECT_EQ(one.objects[1].pred_id, 0);
  EXPECT_EQ(one.unmatched_predictions, 0u);
  EXPECT_THROW((void)match_instances(LabelImage(3, 3), gt, {5}, 0.5), std::invalid_argument);
}

TEST(Summary, MeanMedianP95AndEmpty) {
  const Summary s = summarize({4, 1, 100, 3, 2});
  EXPECT_DOUBLE_EQ(s.mean, 22.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_NEAR(s.p95, 4 + 0.8 * 96, 1e-12);
  EXPECT_TRUE(std::isnan(summarize({}).mean));
}

TEST(EvalParamsTest, Validation) {
  EvalParams p;
  EXPECT_NO_THROW(p.validate());
  p.pairs = 11;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.match_iou = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.min_gt_length_m = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.threads = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::eval
