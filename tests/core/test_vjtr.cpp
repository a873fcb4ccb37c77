// VJTR against analytic scenes: a tilted plane seen through a pinhole with skew, with holes,
// background and occluder depth bled across the mask contour, mixed pixels, and a concave
// object of two separate surfaces.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "objrecon/core/camera.hpp"
#include "objrecon/core/reconstruct.hpp"
#include "objrecon/core/vjtr.hpp"

namespace objrecon {
namespace {

constexpr int kW = 160, kH = 120;

Intrinsics camera() {
  Intrinsics K;
  K.fx = 200;
  K.fy = 210;
  K.cx = 80.5;
  K.cy = 60.25;
  K.skew = 0.7;
  return K;
}

/// Depth of the plane n.X = d along the ray of pixel (u, v).
double plane_depth(const Intrinsics& K, double u, double v, const Eigen::Vector3d& n, double d) {
  const Eigen::Vector3d r = pixel_ray(K, u, v);
  return d / n.dot(r);
}

struct Scene {
  Frame frame;
  Instance inst;
  Eigen::Vector3d n{0.2, -0.1, 1.0};
  double d = 1.0;
};

/// A tilted plane filling the frame; the instance is the box [30, 130) x [20, 100).
Scene plane_scene() {
  Scene s;
  s.n.normalize();
  s.frame.intrinsics = camera();
  s.frame.color = ColorImage(kW, kH, Rgb8{10, 20, 30});
  s.frame.depth = DepthImage(kW, kH, 0.0f);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      s.frame.depth.at(u, v) = static_cast<float>(plane_depth(s.frame.intrinsics, u, v, s.n, s.d));
      s.frame.color.at(u, v) = Rgb8{static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(v), 7};
    }
  s.inst.mask = MaskImage(kW, kH, 0);
  for (int v = 20; v < 100; ++v)
    for (int u = 30; u < 130; ++u) s.inst.mask.at(u, v) = 1;
  s.inst.class_id = 4;
  s.inst.class_name = "box";
  s.inst.box = mask_bbox(s.inst.mask);
  return s;
}

/// Largest depth error of the output against the plane, metres.
double max_plane_error(const Scene& s, const VjtrResult& r) {
  double worst = 0;
  for (const auto& p : r.points) {
    const double z = plane_depth(s.frame.intrinsics, p.u, p.v, s.n, s.d);
    const Eigen::Vector3d truth = backproject(s.frame.intrinsics, p.u, p.v, z);
    worst = std::max(worst, (p.p.cast<double>() - truth).norm());
  }
  return worst;
}

TEST(Camera, BackprojectInvertsProjectWithSkew) {
  const Intrinsics K = camera();
  const Eigen::Vector3d p(0.13, -0.07, 1.7);
  const Eigen::Vector2d uv = project(K, p);
  EXPECT_LT((backproject(K, uv.x(), uv.y(), p.z()) - p).norm(), 1e-12);
  // Eq. (1): tau [u v 1]^T = F_I W with tau = Z.
  const Eigen::Vector3d h = K.matrix() * p;
  EXPECT_NEAR(h.x() / h.z(), uv.x(), 1e-12);
  EXPECT_NEAR(h.y() / h.z(), uv.y(), 1e-12);
}

TEST(Vjtr, StrideLatticeSelectsAFifthAndCoversEveryPixel) {
  EXPECT_EQ(stride_lattice_offset(5), 2);
  const Scene s = plane_scene();
  const auto sel = select_points(s.inst.mask, s.inst.box, PointSelection::Stride, 5);
  EXPECT_EQ(sel.size(), 100u * 80u / 5u);
  // Every mask pixel lies within sqrt(5)/sqrt(2) ~ 1.58 px of a selected pixel.
  MaskImage chosen(kW, kH, 0);
  for (auto i : sel) chosen.at(s.inst.box.u0 + static_cast<int>(i % 100), s.inst.box.v0 + static_cast<int>(i / 100)) = 1;
  for (int v = 21; v < 99; ++v)
    for (int u = 31; u < 129; ++u) {
      bool near = false;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -2; du <= 2; ++du) near |= du * du + dv * dv <= 2.5 && chosen.at(u + du, v + dv);
      ASSERT_TRUE(near) << u << "," << v;
    }
  EXPECT_EQ(select_points(s.inst.mask, s.inst.box, PointSelection::All, 5).size(), 8000u);
  EXPECT_EQ(select_points(s.inst.mask, s.inst.box, PointSelection::Contour, 5).size(), 2u * (100 + 80) - 4);
}

TEST(Vjtr, CleanPlaneIsReconstructedExactlyWithProvenance) {
  const Scene s = plane_scene();
  VjtrParams p;
  p.drop_within_px = 0;
  p.max_tilt_deg = 90;
  const auto r = vjtr(s.frame, s.inst, 3, p);
  EXPECT_EQ(r.w, 8000u);
  EXPECT_EQ(r.k, 1600u);
  EXPECT_EQ(r.points.size(), r.k);
  EXPECT_EQ(r.repaired + r.recovered, 0u);
  EXPECT_LT(max_plane_error(s, r), 1e-6);
  for (const auto& pt : r.points) {
    EXPECT_EQ(pt.instance, 3);
    EXPECT_EQ(pt.class_id, 4);
    EXPECT_EQ(pt.color, s.frame.color.at(pt.u, pt.v));
    EXPECT_TRUE(s.inst.mask.at(pt.u, pt.v));
  }
}

TEST(Vjtr, DefaultDropsTheContourRing) {
  const Scene s = plane_scene();
  const auto r = vjtr(s.frame, s.inst, 1, VjtrParams{});
  for (const auto& pt : r.points) {
    EXPECT_TRUE(pt.u > 30 && pt.u < 129 && pt.v > 20 && pt.v < 99) << pt.u << "," << pt.v;
  }
  EXPECT_LT(max_plane_error(s, r), 1e-6);
}

TEST(Vjtr, HolesAreRecoveredOnTheSurface) {
  Scene s = plane_scene();
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> U(35, 124), V(25, 94);
  for (int i = 0; i < 800; ++i) s.frame.depth.at(U(rng), V(rng)) = 0.0f;
  for (int v = 50; v < 58; ++v)
    for (int u = 60; u < 70; ++u) s.frame.depth.at(u, v) = 0.0f;  // a large hole
  VjtrParams p;
  const auto surf = vjtr(s.frame, s.inst, 1, p);
  EXPECT_GT(surf.recovered, 100u);
  EXPECT_LT(max_plane_error(s, surf), 2e-4);  // a plane in inverse depth is exact
  p.depth = DepthMode::Raw;
  const auto raw = vjtr(s.frame, s.inst, 1, p);
  EXPECT_EQ(raw.recovered, 0u);
  EXPECT_LT(raw.points.size(), surf.points.size());
  p.depth = DepthMode::Recover;  // paper: 5x5 mask-restricted mean
  const auto rec = vjtr(s.frame, s.inst, 1, p);
  EXPECT_GT(rec.recovered, 100u);
  EXPECT_LT(max_plane_error(s, rec), 5e-3);
}

/// Puts foreign depth into the mask's outer `width` px on the right side.
void bleed_right(Scene& s, int width, float depth_offset) {
  for (int v = 20; v < 100; ++v)
    for (int u = 130 - width; u < 130; ++u) s.frame.depth.at(u, v) += depth_offset;
}

TEST(Vjtr, BackgroundBleedIsRepairedOrDropped) {
  for (int width : {3, 8, 14}) {
    Scene s = plane_scene();
    bleed_right(s, width, 0.30f);
    const auto r = vjtr(s.frame, s.inst, 1, VjtrParams{});
    EXPECT_LT(max_plane_error(s, r), 5e-3) << "bleed width " << width;
    EXPECT_GT(r.points.size(), 0.9 * static_cast<double>(r.k)) << "bleed width " << width;
    VjtrParams raw;
    raw.depth = DepthMode::Raw;
    EXPECT_GT(max_plane_error(s, vjtr(s.frame, s.inst, 1, raw)), 0.2);  // the oracle can fail
  }
}

TEST(Vjtr, OccluderBleedAndMixedPixelsAreRemoved) {
  Scene s = plane_scene();
  bleed_right(s, 4, -0.08f);  // an occluder 8 cm in front
  for (int u = 30; u < 130; ++u) s.frame.depth.at(u, 20) += 0.025f;  // mixed pixels, 25 mm off
  for (int u = 30; u < 130; ++u) s.frame.depth.at(u, 21) += 0.003f;  // within sensor noise
  VjtrParams p;
  p.drop_within_px = 0;
  const auto r = vjtr(s.frame, s.inst, 1, p);
  EXPECT_LT(max_plane_error(s, r), 5e-3);
  EXPECT_GT(r.repaired, 0u);
}

TEST(Vjtr, ReusedWorkspaceAndResultGiveTheFreshResult) {
  // Instances of other sizes and kinds in turn through one workspace and one result.
  std::vector<Scene> scenes;
  scenes.push_back(plane_scene());
  bleed_right(scenes.back(), 8, 0.30f);
  scenes.push_back(plane_scene());
  for (int v = 40; v < 80; ++v)
    for (int u = 55; u < 105; ++u) scenes.back().frame.depth.at(u, v) += 0.06f;
  scenes.push_back(plane_scene());
  for (int v = 20; v < 100; ++v)
    for (int u = 30; u < 130; ++u) scenes.back().inst.mask.at(u, v) = (u < 70 && v < 60) ? 1 : 0;
  scenes.back().inst.box = mask_bbox(scenes.back().inst.mask);
  scenes.push_back(scenes.front());
  VjtrWorkspace ws;
  VjtrResult r;
  for (const auto mode : {DepthMode::Surface, DepthMode::Recover, DepthMode::Raw}) {
    VjtrParams p;
    p.depth = mode;
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      const Scene& s = scenes[k];
      vjtr(s.frame, s.inst, 2, p, nullptr, ws, r);
      const VjtrResult fresh = vjtr(s.frame, s.inst, 2, p);
      ASSERT_EQ(r.points.size(), fresh.points.size()) << k;
      EXPECT_GT(r.points.size(), 0u);
      for (std::size_t i = 0; i < r.points.size(); ++i) {
        EXPECT_EQ(r.points[i].p, fresh.points[i].p);
        EXPECT_EQ(r.points[i].u, fresh.points[i].u);
        EXPECT_EQ(r.points[i].v, fresh.points[i].v);
      }
      EXPECT_TRUE(r.source == fresh.source);
      EXPECT_EQ(r.w, fresh.w);
      EXPECT_EQ(r.k, fresh.k);
      EXPECT_EQ(r.recovered, fresh.recovered);
      EXPECT_EQ(r.repaired, fresh.repaired);
      EXPECT_EQ(r.unresolved, fresh.unresolved);
      EXPECT_EQ(r.edge_dropped, fresh.edge_dropped);
    }
  }
}

TEST(Vjtr, ConcaveObjectKeepsBothSurfaces) {
  // A mug seen from above: its inside, 6 cm deeper, is a surface of its own.
  Scene s = plane_scene();
  for (int v = 40; v < 80; ++v)
    for (int u = 55; u < 105; ++u) s.frame.depth.at(u, v) += 0.06f;
  VjtrParams p;
  const auto r = vjtr(s.frame, s.inst, 1, p);
  std::size_t inside = 0;
  for (const auto& pt : r.points) {
    const bool in = pt.u >= 57 && pt.u < 103 && pt.v >= 42 && pt.v < 78;
    if (!in) continue;
    ++inside;
    const double z = plane_depth(s.frame.intrinsics, pt.u, pt.v, s.n, s.d) + 0.06;
    EXPECT_NEAR(pt.p.z(), z, 1e-5);
  }
  EXPECT_GT(inside, 300u);
}

TEST(Vjtr, GrazingContourPointsAreDroppedOnlyWhereTheDepthIsNoisy) {
  Scene s = plane_scene();
  s.n = Eigen::Vector3d(std::tan(70.0 * M_PI / 180.0), 0.0, 1.0).normalized();  // 70 deg tilt
  s.d = 0.15;
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) s.frame.depth.at(u, v) = static_cast<float>(plane_depth(s.frame.intrinsics, u, v, s.n, s.d));
  VjtrParams p;
  const auto exact = vjtr(s.frame, s.inst, 1, p);
  VjtrParams ring_only = p;
  ring_only.max_tilt_deg = 90;
  EXPECT_EQ(exact.edge_dropped, vjtr(s.frame, s.inst, 1, ring_only).edge_dropped);  // exact depth stays
  EXPECT_GT(exact.edge_dropped, 0u);
  EXPECT_LT(max_plane_error(s, exact), 1e-5);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> noise(-0.004f, 0.004f);
  for (auto& z : s.frame.depth.data) z += noise(rng);
  const auto noisy = vjtr(s.frame, s.inst, 1, p);
  EXPECT_GT(noisy.edge_dropped, exact.edge_dropped + 30);
}

TEST(Vjtr, EmptyMaskGivesNoPointsAndBadInputThrows) {
  Scene s = plane_scene();
  Instance empty;
  empty.mask = MaskImage(kW, kH, 0);
  EXPECT_TRUE(vjtr(s.frame, empty, 1, VjtrParams{}).points.empty());
  Instance wrong;
  wrong.mask = MaskImage(10, 10, 1);
  EXPECT_THROW((void)vjtr(s.frame, wrong, 1, VjtrParams{}), std::invalid_argument);
  VjtrParams p;
  p.stride = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.tol_abs_m = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
  EXPECT_THROW((void)parse_point_selection("every"), std::invalid_argument);
  EXPECT_THROW((void)parse_depth_mode("learnt"), std::invalid_argument);
}

TEST(Reconstruct, OverlapGoesToTheEarlierInstanceAndNormalizeIsOptional) {
  Scene s = plane_scene();
  Instance second = s.inst;
  second.mask = MaskImage(kW, kH, 0);
  for (int v = 20; v < 100; ++v)
    for (int u = 100; u < 150; ++u) second.mask.at(u, v) = 1;
  second.class_id = 9;
  second.box = mask_bbox(second.mask);
  ReconstructParams rp;
  const auto rec = reconstruct(s.frame, {s.inst, second}, rp);
  ASSERT_EQ(rec.objects.size(), 2u);
  EXPECT_EQ(rec.instances.at(110, 50), 1);  // overlap: the first instance
  EXPECT_EQ(rec.instances.at(140, 50), 2);
  EXPECT_EQ(rec.objects[1].w, 20u * 80u);
  for (const auto& pt : rec.objects[1].points) {
    EXPECT_GE(pt.u, 130);
    EXPECT_EQ(pt.instance, 2);
    EXPECT_EQ(pt.class_id, 9);
  }
  rp.normalize = true;  // Eq. (12)-(14)
  const auto nrm = reconstruct(s.frame, {s.inst}, rp);
  float lo = 1, hi = 0;
  for (const auto& pt : nrm.objects[0].points) {
    lo = std::min({lo, pt.p.x(), pt.p.y(), pt.p.z()});
    hi = std::max({hi, pt.p.x(), pt.p.y(), pt.p.z()});
  }
  EXPECT_FLOAT_EQ(lo, 0.0f);
  EXPECT_FLOAT_EQ(hi, 1.0f);
  const ColorImage rgb = segmented_rgb(s.frame, rec.instances);
  EXPECT_EQ(rgb.at(5, 5), (Rgb8{0, 0, 0}));
  EXPECT_EQ(rgb.at(50, 50), s.frame.color.at(50, 50));
}

}  // namespace
}  // namespace objrecon

// ---- learned mode (Eq. (8)-(9) with K learned): fusion of a DepthEstimate with raw depth ----
namespace objrecon {
namespace {

/// An estimate that holds `fn(u, v)` at each cell centre of the square over the instance.
template <typename Fn>
DepthEstimate grid_estimate(int u0, int v0, int side, int n, Fn fn, float conf = 0.9f) {
  DepthEstimate e;
  e.u0 = u0, e.v0 = v0, e.side = side, e.n = n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double u = u0 + (j + 0.5) * side / n - 0.5, v = v0 + (i + 0.5) * side / n - 0.5;
      e.depth.push_back(static_cast<float>(fn(u, v)));
      e.confidence.push_back(conf);
    }
  return e;
}

TEST(DepthEstimate, BilinearSampleIsExactForAffineGridsAndClamps) {
  // depth = 2 + 0.01 u + 0.02 v at the cell centres; bilinear interpolation reproduces it inside.
  const DepthEstimate e = grid_estimate(10, 20, 40, 8, [](double u, double v) { return 2 + 0.01 * u + 0.02 * v; });
  for (int v = 23; v <= 56; v += 3)
    for (int u = 13; u <= 46; u += 3) EXPECT_NEAR(e.sample(u, v).first, 2 + 0.01 * u + 0.02 * v, 1e-5) << u << "," << v;
  // Outside the centres of the border cells: the border value (clamped).
  EXPECT_FLOAT_EQ(e.sample(-100, -100).first, e.depth.front());
  EXPECT_FLOAT_EQ(e.sample(1000, 1000).first, e.depth.back());
  EXPECT_FLOAT_EQ(e.sample(30, 40).second, 0.9f);
}

/// Every pixel of the instance selected, no contour ring or grazing drop: the depth mode alone.
VjtrParams every_pixel(DepthMode mode) {
  VjtrParams p;
  p.depth = mode;
  p.selection = PointSelection::All;
  p.drop_within_px = 0;
  p.max_tilt_deg = 90;
  return p;
}

TEST(VjtrLearned, RepairsBledDepthWithTheEstimateAndKeepsAgreeingRawDepth) {
  Scene s = plane_scene();
  const Intrinsics K = s.frame.intrinsics;
  // Background bled into a 3 px strip along the left edge; holes in the middle.
  for (int v = 20; v < 100; ++v)
    for (int u = 30; u < 33; ++u) s.frame.depth.at(u, v) = 2.5f;
  for (int v = 50; v < 60; ++v)
    for (int u = 70; u < 80; ++u) s.frame.depth.at(u, v) = 0.0f;
  const DepthEstimate e = grid_estimate(20, 5, 120, 64, [&](double u, double v) { return plane_depth(K, u, v, s.n, s.d); });
  VjtrParams p = every_pixel(DepthMode::Learned);
  const VjtrResult r = vjtr(s.frame, s.inst, 1, p, &e);
  EXPECT_EQ(r.k, 100u * 80u);
  EXPECT_EQ(r.points.size(), r.k);
  EXPECT_EQ(r.low_confidence, 0u);
  EXPECT_EQ(r.recovered, 100u);      // the holes
  EXPECT_EQ(r.repaired, 3u * 80u);   // the bled strip
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const auto& q = r.points[i];
    EXPECT_NEAR(q.p.z(), plane_depth(K, q.u, q.v, s.n, s.d), 2e-4) << q.u << "," << q.v;
    if (r.source[i] == DepthSource::Raw) {
      EXPECT_EQ(q.p.z(), s.frame.depth.at(q.u, q.v));  // raw kept as measured
    }
  }
}

TEST(VjtrLearned, DropsAndCountsLowConfidenceAndNeedsAnEstimate) {
  Scene s = plane_scene();
  const Intrinsics K = s.frame.intrinsics;
  DepthEstimate e = grid_estimate(20, 5, 120, 60, [&](double u, double v) { return plane_depth(K, u, v, s.n, s.d); });
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 30; ++j) e.confidence[static_cast<std::size_t>(i) * 60 + j] = 0.1f;  // left half unsure
  VjtrParams p = every_pixel(DepthMode::Learned);
  const VjtrResult r = vjtr(s.frame, s.inst, 1, p, &e);
  // Cell j < 30 covers u < 20 + 30 * 2 = 80; bilinear blending at u in [79, 81) mixes both sides.
  std::size_t expect_low = 0;
  for (int u = 30; u < 130; ++u)
    if (e.sample(u, 50).second < 0.5f) expect_low += 80;
  EXPECT_EQ(r.low_confidence, expect_low);
  EXPECT_EQ(r.points.size() + r.low_confidence, r.k);
  EXPECT_EQ(r.unresolved, 0u);
  for (const auto& q : r.points) EXPECT_GE(q.u, 79);
  EXPECT_THROW((void)vjtr(s.frame, s.inst, 1, p, nullptr), std::invalid_argument);
  const DepthEstimate none;
  const VjtrResult r0 = vjtr(s.frame, s.inst, 1, p, &none);
  EXPECT_TRUE(r0.points.empty());
  EXPECT_EQ(r0.unresolved, r0.k);
  ReconstructParams rp;
  rp.vjtr = p;
  EXPECT_THROW(rp.validate(), std::invalid_argument);  // learned without an estimator
  EXPECT_EQ(parse_depth_mode("learned"), DepthMode::Learned);
  EXPECT_EQ(to_string(DepthMode::Learned), "learned");
}

// ---- hybrid mode: learned where confident, the surface where not ----

TEST(VjtrHybrid, RepairsLowConfidencePointsFromTheSurfaceAndKeepsTheLearnedElsewhere) {
  Scene s = plane_scene();
  const Intrinsics K = s.frame.intrinsics;
  // Background bled into the left 3 px and a hole in the left half; the estimate there is
  // unsure (cells j < 30, u < 80) *and* 5 cm wrong, so only the surface gives the right depth.
  for (int v = 20; v < 100; ++v)
    for (int u = 30; u < 33; ++u) s.frame.depth.at(u, v) = 2.5f;
  for (int v = 50; v < 60; ++v)
    for (int u = 50; u < 60; ++u) s.frame.depth.at(u, v) = 0.0f;
  // A bled strip on the right edge, where the estimate is confident and right.
  for (int v = 20; v < 100; ++v)
    for (int u = 127; u < 130; ++u) s.frame.depth.at(u, v) = 2.5f;
  DepthEstimate e = grid_estimate(20, 5, 120, 60, [&](double u, double v) {
    return plane_depth(K, u, v, s.n, s.d) + (u < 76 ? 0.05 : 0.0);  // wrong inside the unsure cells
  });
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 30; ++j) e.confidence[static_cast<std::size_t>(i) * 60 + j] = 0.1f;
  VjtrParams p = every_pixel(DepthMode::Learned);
  const VjtrResult learned = vjtr(s.frame, s.inst, 1, p, &e);
  p.depth = DepthMode::Hybrid;
  const VjtrResult r = vjtr(s.frame, s.inst, 1, p, &e);
  p.depth = DepthMode::Surface;
  const VjtrResult surf = vjtr(s.frame, s.inst, 1, p);

  std::size_t expect_low = 0;  // selected pixels whose sampled confidence is < 0.5
  for (int v = 20; v < 100; ++v)
    for (int u = 30; u < 130; ++u) expect_low += e.sample(u, v).second < 0.5f;
  ASSERT_GT(expect_low, 3000u);
  EXPECT_EQ(learned.low_confidence, expect_low);  // learned drops them
  EXPECT_EQ(learned.points.size(), r.k - expect_low);
  // Hybrid: all come back (the surface resolves every one of them), none dropped.
  EXPECT_EQ(r.surface_fallback, expect_low);
  EXPECT_EQ(r.low_confidence, 0u);
  EXPECT_EQ(r.unresolved, 0u);
  EXPECT_EQ(r.points.size(), r.k);
  EXPECT_EQ(r.recovered, 100u);            // the hole, filled from the surface
  EXPECT_EQ(r.repaired, 2u * 3u * 80u);    // both bled strips
  // Oracles: low-confidence points have Surface mode's depth at that pixel, confident ones
  // Learned mode's; every point lies on the plane.
  auto key = [](const ObjectPoint& q) { return static_cast<std::size_t>(q.v) * kW + q.u; };
  std::vector<float> z_surf(kW * kH, -1.0f), z_learned(kW * kH, -1.0f);
  for (const auto& q : surf.points) z_surf[key(q)] = q.p.z();
  for (const auto& q : learned.points) z_learned[key(q)] = q.p.z();
  for (const auto& q : r.points) {
    const bool unsure = e.sample(q.u, q.v).second < 0.5f;
    EXPECT_EQ(q.p.z(), unsure ? z_surf[key(q)] : z_learned[key(q)]) << q.u << "," << q.v;
    EXPECT_NEAR(q.p.z(), plane_depth(K, q.u, q.v, s.n, s.d), 2e-4) << q.u << "," << q.v;
  }
}

TEST(VjtrHybrid, DropsOnlyWhereBothFailAndNeedsAnEstimate) {
  Scene s = plane_scene();
  const Intrinsics K = s.frame.intrinsics;
  // No depth at all in u < 60: pixels more than max_fill_radius (12 px) from valid depth have
  // no surface; the estimate is unsure on u < 80.
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < 60; ++u) s.frame.depth.at(u, v) = 0.0f;
  DepthEstimate e = grid_estimate(20, 5, 120, 60, [&](double u, double v) { return plane_depth(K, u, v, s.n, s.d); });
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 30; ++j) e.confidence[static_cast<std::size_t>(i) * 60 + j] = 0.1f;
  VjtrParams p = every_pixel(DepthMode::Hybrid);
  const VjtrResult r = vjtr(s.frame, s.inst, 1, p, &e);
  std::size_t expect_low = 0;
  for (int v = 20; v < 100; ++v)
    for (int u = 30; u < 130; ++u) expect_low += e.sample(u, v).second < 0.5f;
  // Every point is accounted for: kept (learned or surface) or dropped for low confidence.
  EXPECT_EQ(r.points.size() + r.low_confidence, r.k);
  EXPECT_EQ(r.surface_fallback + r.low_confidence, expect_low);
  EXPECT_EQ(r.unresolved, 0u);
  // The surface reaches at most 12 px into the hole (nothing kept at u < 48); from u = 50 on,
  // two or more valid columns lie in the window and every point is kept.
  std::vector<int> kept_in_column(kW, 0);
  for (const auto& q : r.points) {
    EXPECT_GE(q.u, 48);
    ++kept_in_column[q.u];
    EXPECT_NEAR(q.p.z(), plane_depth(K, q.u, q.v, s.n, s.d), 2e-4) << q.u << "," << q.v;
  }
  for (int u = 50; u < 130; ++u) EXPECT_EQ(kept_in_column[u], 80) << u;
  EXPECT_GE(r.low_confidence, 18u * 80u);
  EXPECT_LE(r.low_confidence, 20u * 80u);
  // No estimate at all: every point goes to the surface; no estimate pointer: an error.
  const DepthEstimate none;
  const VjtrResult r0 = vjtr(s.frame, s.inst, 1, p, &none);
  EXPECT_EQ(r0.surface_fallback + r0.low_confidence, r0.k);
  EXPECT_EQ(r0.points.size(), r0.surface_fallback);
  EXPECT_THROW((void)vjtr(s.frame, s.inst, 1, p, nullptr), std::invalid_argument);
  ReconstructParams rp;
  rp.vjtr = p;
  EXPECT_THROW(rp.validate(), std::invalid_argument);  // hybrid without an estimator
  EXPECT_EQ(parse_depth_mode("hybrid"), DepthMode::Hybrid);
  EXPECT_EQ(to_string(DepthMode::Hybrid), "hybrid");
  EXPECT_TRUE(uses_estimate(DepthMode::Hybrid) && uses_estimate(DepthMode::Learned));
  EXPECT_FALSE(uses_estimate(DepthMode::Surface));
}

TEST(VjtrHybrid, SurfaceFirstTakesTheSurfaceWhereItResolvesAndTheNetworkWhereItDoesNot) {
  Scene s = plane_scene();
  const Intrinsics K = s.frame.intrinsics;
  // No depth in u < 60 (the surface reaches 12 px into it at most); the estimate is exact and
  // confident everywhere except cells j >= 50 (u >= 120), where it is unsure and 5 cm off.
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < 60; ++u) s.frame.depth.at(u, v) = 0.0f;
  DepthEstimate e = grid_estimate(20, 5, 120, 60, [&](double u, double v) {
    return plane_depth(K, u, v, s.n, s.d) + (u >= 124 ? 0.05 : 0.0);
  });
  for (int i = 0; i < 60; ++i)
    for (int j = 50; j < 60; ++j) e.confidence[static_cast<std::size_t>(i) * 60 + j] = 0.1f;
  VjtrParams p = every_pixel(DepthMode::Surface);
  const VjtrResult surf = vjtr(s.frame, s.inst, 1, p);
  p.depth = DepthMode::Hybrid;
  p.hybrid_primary = HybridPrimary::Surface;
  const VjtrResult r = vjtr(s.frame, s.inst, 1, p, &e);
  // Every point is kept: the surface resolves all but the deep part of the hole, where the
  // network is confident and exact.
  EXPECT_EQ(r.points.size(), r.k);
  EXPECT_EQ(r.low_confidence, 0u);
  EXPECT_EQ(r.surface_fallback, surf.points.size());
  EXPECT_LT(surf.points.size(), r.k);
  std::vector<float> z_surf(kW * kH, -1.0f);
  for (const auto& q : surf.points) z_surf[static_cast<std::size_t>(q.v) * kW + q.u] = q.p.z();
  std::size_t from_network = 0;
  for (const auto& q : r.points) {
    const float zs = z_surf[static_cast<std::size_t>(q.v) * kW + q.u];
    if (zs >= 0) {
      EXPECT_EQ(q.p.z(), zs) << q.u << "," << q.v;  // the surface's depth where it has one
    } else {
      ++from_network;
      EXPECT_LT(q.u, 50) << "only the deep part of the hole needs the network";
    }
    EXPECT_NEAR(q.p.z(), plane_depth(K, q.u, q.v, s.n, s.d), 2e-4) << q.u << "," << q.v;
  }
  EXPECT_EQ(from_network, r.k - surf.points.size());
  EXPECT_GE(from_network, 18u * 80u);
  // Where the network is unsure too, those points are dropped and counted.
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 15; ++j) e.confidence[static_cast<std::size_t>(i) * 60 + j] = 0.1f;  // u < 50
  const VjtrResult r2 = vjtr(s.frame, s.inst, 1, p, &e);
  EXPECT_EQ(r2.points.size() + r2.low_confidence, r2.k);
  EXPECT_GE(r2.low_confidence, 18u * 80u - 80u);
  EXPECT_EQ(parse_hybrid_primary("surface"), HybridPrimary::Surface);
  EXPECT_EQ(to_string(HybridPrimary::Learned), "learned");
  EXPECT_THROW((void)parse_hybrid_primary("both"), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon
