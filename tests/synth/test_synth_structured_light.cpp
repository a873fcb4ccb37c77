// Structured-light (xtion) model: measured statistics against its parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "objrecon/core/camera.hpp"
#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/structured_light.hpp"
#include "synth/synth_fixtures.hpp"

using namespace objrecon;
using namespace objrecon::synth;
using objrecon::testing::facing_plane;
using objrecon::testing::moments;

namespace {

const Intrinsics K = ycbv_intrinsics();

RenderResult render640(const std::vector<RenderObject>& objs) { return render(objs, K, RasterParams{}); }

/// A vertical strip from camera-frame x0 to x1 at depth z, facing the camera.
RenderObject strip(const TriangleMesh& quad, double x_centre, double z, std::uint16_t id) {
  RenderObject o = facing_plane(quad, z, 0, id);
  o.T_cam_obj.translation().x() = x_centre;
  return o;
}

}  // namespace

TEST(SynthStructuredLight, SigmaGrowsWithDepthSquaredAsParameterised) {
  const StructuredLightParams p;
  // Documented values: 1.9 mm at 1 m, 7.7 mm at 2 m (Nguyen et al. 2012: 1.9 mm, 6.1 mm).
  EXPECT_NEAR(p.expected_sigma_m(1.0), 1.91e-3, 0.02e-3);
  EXPECT_NEAR(p.expected_sigma_m(2.0), 4 * p.expected_sigma_m(1.0), 1e-12);
  const TriangleMesh wall = make_quad(8, 8);
  for (const double z : {1.0, 2.0}) {
    const RenderResult view = render640({facing_plane(wall, z)});
    Rng rng(17);
    const DepthImage d = simulate_structured_light(view, K, {0, 0.8}, p, rng);
    std::vector<double> res;
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (d.data[k] > 0) res.push_back(static_cast<double>(d.data[k]) - static_cast<double>(view.depth.data[k]));
    }
    ASSERT_GT(res.size(), 300000u);
    const auto m = moments(res);
    EXPECT_NEAR(m.sd, p.expected_sigma_m(z), 0.03 * p.expected_sigma_m(z)) << "z = " << z;
    EXPECT_NEAR(m.mean, 0.0, 0.1 * p.expected_sigma_m(z)) << "z = " << z;
  }
}

TEST(SynthStructuredLight, DepthIsQuantisedInDisparity) {
  const StructuredLightParams p;
  const TriangleMesh wall = make_quad(8, 8);
  const RenderResult view = render640({facing_plane(wall, 1.3, 0.4)});
  Rng rng(2);
  const DepthImage d = simulate_structured_light(view, K, {0, 0.8}, p, rng);
  const double fb = p.ir_focal_px * p.baseline_m;
  std::size_t checked = 0;
  for (float z : d.data) {
    if (z <= 0) continue;
    const double steps = fb / z / p.disparity_step_px;  // a whole number of 1/8 px steps
    ASSERT_NEAR(steps, std::round(steps), 1e-3);
    ++checked;
  }
  EXPECT_GT(checked, 100000u);
}

TEST(SynthStructuredLight, HoleRateOnAWallIsTheDropout) {
  StructuredLightParams p;
  p.dropout = 0.01;
  const TriangleMesh wall = make_quad(8, 8);
  const RenderResult view = render640({facing_plane(wall, 1.0)});
  Rng rng(5);
  const DepthImage d = simulate_structured_light(view, K, {0, 0.8}, p, rng);
  double holes = 0;
  for (float z : d.data) holes += z == 0;
  const double n = static_cast<double>(d.size());
  EXPECT_NEAR(holes / n, p.dropout, 4 * std::sqrt(p.dropout * (1 - p.dropout) / n));
}

TEST(SynthStructuredLight, HolesBeyondTheIncidenceLimitAndOnDarkSurfaces) {
  StructuredLightParams p;
  p.dropout = 0;
  const TriangleMesh wall = make_quad(8, 8);
  const RenderResult view = render640({facing_plane(wall, 1.2, 78 * M_PI / 180)});
  Rng rng(9);
  const DepthImage d = simulate_structured_light(view, K, {0, 0.8}, p, rng);
  std::size_t beyond = 0, within = 0;
  for (int v = 0; v < view.depth.height; ++v) {
    for (int u = 0; u < view.depth.width; ++u) {
      const double z = view.depth.at(u, v);
      if (z < p.min_depth_m + 0.02 || z > p.max_depth_m - 0.05) continue;  // out of range: holes too
      const Eigen::Vector3d ray = backproject(K, u, v, 1).normalized();
      const double theta = std::acos(std::abs(view.normal.at(u, v).cast<double>().dot(ray))) * 180 / M_PI;
      if (theta > p.max_incidence_deg + 0.05) {
        EXPECT_EQ(d.at(u, v), 0.0f) << u << "," << v << " theta " << theta;
        ++beyond;
      } else if (theta < p.max_incidence_deg - 0.05) {
        EXPECT_GT(d.at(u, v), 0.0f) << u << "," << v << " theta " << theta;
        ++within;
      }
    }
  }
  EXPECT_GT(beyond, 10000u);
  EXPECT_GT(within, 10000u);
  // A surface darker than min_ir_albedo in the near infrared returns nothing.
  const RenderResult flat = render640({facing_plane(wall, 1.0)});
  const DepthImage dark = simulate_structured_light(flat, K, {0, 0.5 * p.min_ir_albedo}, p, rng);
  for (float z : dark.data) ASSERT_EQ(z, 0.0f);
}

TEST(SynthStructuredLight, ShadowBandBesideAnEdgeHasTheBaselineWidth) {
  StructuredLightParams p;
  p.dropout = 0;
  p.lateral_sigma_px = 0;  // a sharp edge, to measure the band
  const TriangleMesh bg = make_quad(8, 8), fg = make_quad(0.25, 8);
  const double zf = 0.8, zb = 1.2;
  const RenderResult view = render640({strip(fg, 0.02, zf, 1), facing_plane(bg, zb, 0, 2)});
  Rng rng(1);
  const DepthImage d = simulate_structured_light(view, K, {0, 0.8, 0.8}, p, rng);
  const MaskImage shadow = projector_shadow(view.depth, K, p);
  // Projector at +x: the band lies left of the strip's left edge, f b (1/zf - 1/zb) px wide.
  const double expected = K.fx * p.baseline_m * (1 / zf - 1 / zb);
  std::vector<double> widths;
  for (int v = 0; v < view.depth.height; v += 7) {
    int edge = 0;
    while (edge < view.depth.width && view.owner.at(edge, v) != 1) ++edge;
    ASSERT_LT(edge, view.depth.width);
    int w = 0;
    for (int u = edge - 1; u >= 0 && d.at(u, v) == 0; --u) ++w;
    widths.push_back(w);
    for (int u = edge - w; u < edge; ++u) EXPECT_EQ(shadow.at(u, v), 1);
    for (int u = edge + 1; u < view.depth.width; ++u) {  // the strip and everything right of it are lit
      ASSERT_EQ(shadow.at(u, v), 0) << u << "," << v;
    }
  }
  EXPECT_NEAR(moments(widths).mean, expected, 1.0);
}

TEST(SynthStructuredLight, LateralNoiseShiftsDepthEdgesOnly) {
  StructuredLightParams p;
  p.dropout = 0;
  const TriangleMesh bg = make_quad(8, 8), fg = make_quad(0.25, 8);
  const RenderResult view = render640({strip(fg, 0.02, 0.8, 1), facing_plane(bg, 1.2, 0, 2)});
  Rng rng(4);
  const DepthImage d = simulate_structured_light(view, K, {0, 0.8, 0.8}, p, rng);
  int right = 0;  // the strip's right edge (no shadow there)
  for (int u = view.depth.width - 1; u > 0; --u) {
    if (view.owner.at(u, 240) == 1) {
      right = u;
      break;
    }
  }
  const double sigma_px = p.lateral_sigma_px * K.fx / p.ir_focal_px;
  std::size_t swapped = 0, near = 0;
  for (int v = 20; v < view.depth.height - 20; ++v) {
    for (int u = right - 15; u <= right + 15; ++u) {
      if (d.at(u, v) == 0) continue;
      const bool fg_depth = std::abs(d.at(u, v) - 0.8f) < 0.05f;
      const bool fg_pixel = view.owner.at(u, v) == 1;
      if (std::abs(u - right) > 3 * sigma_px + 2) {
        ASSERT_EQ(fg_depth, fg_pixel) << "far from the edge at " << u << "," << v;
      } else {
        ++near;
        swapped += fg_depth != fg_pixel;
      }
    }
  }
  // With sigma = 1.5 px, about a third of the pixels within 1 px of the edge report the other side.
  EXPECT_GT(swapped, near / 50);
  EXPECT_LT(swapped, near / 3);
}
