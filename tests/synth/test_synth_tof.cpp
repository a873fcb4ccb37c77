// Time-of-flight (kinect2) model: measured statistics against its parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "objrecon/core/camera.hpp"
#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/tof.hpp"
#include "synth/synth_fixtures.hpp"

using namespace objrecon;
using namespace objrecon::synth;
using objrecon::testing::facing_plane;
using objrecon::testing::moments;

namespace {

/// Renders camera-frame objects through the depth camera itself (512 x 424).
RenderResult render_tof(const std::vector<RenderObject>& objs, const TofParams& p) {
  RasterParams rp;
  rp.width = p.width;
  rp.height = p.height;
  return render(objs, p.K, rp);
}

double incidence(const RenderResult& view, const TofParams& p, int u, int v) {
  const Eigen::Vector3d ray = backproject(p.K, u, v, 1).normalized();
  return std::acos(std::min(1.0, std::abs(view.normal.at(u, v).cast<double>().dot(ray))));
}

double rho(const TofParams& p, int u, int v) {
  const double du = (u - p.K.cx) / p.K.cx, dv = (v - p.K.cy) / p.K.cy;
  return std::sqrt(0.5 * (du * du + dv * dv));
}

/// A plane at 45 degrees to the view direction on each side of a crease along y at depth z:
/// concave (a corner seen from inside) or convex (an edge pointing at the camera).
std::vector<RenderObject> wedge(const TriangleMesh& half, double z, bool concave) {
  std::vector<RenderObject> out;
  for (const int side : {-1, 1}) {
    // half: a quad [0, 1] x [-2, 2] in its xy plane (normal +z), hinged on the crease.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 0, z);
    const double a = (concave ? -1 : 1) * side * M_PI / 4;
    T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                 Eigen::AngleAxisd(side > 0 ? M_PI : 0.0, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                 Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    out.push_back({&half, T, static_cast<std::uint16_t>(side > 0 ? 2 : 1)});
  }
  return out;
}

TriangleMesh hinged_half() {
  TriangleMesh m = make_quad(1, 4);
  for (auto& v : m.vertices) v.x() += 0.5f;  // x in [0, 1], the crease on x = 0
  return m;
}

}  // namespace

TEST(SynthTof, NoiseModelIsFankhauser2015) {
  const TofParams p;
  EXPECT_NEAR(p.axial_sigma_m(1.0, 0, 0), 1.3e-3, 1e-12);
  EXPECT_NEAR(p.axial_sigma_m(2.0, 0, 0), 1.7e-3, 1e-12);
  // theta term: 0.1 z^1.5 theta^2 / (pi/2 - theta)^2 mm; at 60 degrees, 1 m: + 0.4 mm.
  EXPECT_NEAR(p.axial_sigma_m(1.0, M_PI / 3, 0), 1.7e-3, 1e-9);
  EXPECT_NEAR(p.axial_sigma_m(1.0, 0, 1.0), 2 * 1.3e-3, 1e-12);  // border gain 1: doubles in the corners
}

TEST(SynthTof, SigmaAt1mAnd2mAndTowardsTheBorder) {
  const TofParams p;
  const TriangleMesh wall = make_quad(12, 12);
  for (const double z : {1.0, 2.0}) {
    const RenderResult view = render_tof({facing_plane(wall, z)}, p);
    Rng rng(21);
    const TofResult r = apply_tof_model(view, {0, 0.8}, p, rng);
    std::vector<double> centre, corner, centre_norm, corner_norm;
    for (int v = 0; v < p.height; ++v) {
      for (int u = 0; u < p.width; ++u) {
        const double zm = r.tof.at(u, v);
        if (zm <= 0) continue;
        ASSERT_NEAR(zm * 1000, std::round(zm * 1000), 1e-3) << "1 mm quantisation";
        const double e = zm - view.depth.at(u, v), rr = rho(p, u, v);
        const double s = std::sqrt(std::pow(p.axial_sigma_m(z, incidence(view, p, u, v), rr), 2) + 1e-6 / 12);
        if (rr < 0.2) centre.push_back(e), centre_norm.push_back(e / s);
        if (rr > 0.8) corner.push_back(e), corner_norm.push_back(e / s);
      }
    }
    ASSERT_GT(centre.size(), 5000u);
    ASSERT_GT(corner.size(), 5000u);
    const double expected = std::sqrt(std::pow(p.axial_sigma_m(z, 0, 0), 2) + 1e-6 / 12);
    EXPECT_NEAR(moments(centre).sd, expected, 0.05 * expected) << "z = " << z;
    EXPECT_NEAR(moments(centre_norm).sd, 1.0, 0.03) << "z = " << z;
    EXPECT_NEAR(moments(corner_norm).sd, 1.0, 0.03) << "z = " << z;
    EXPECT_GT(moments(corner).sd, 1.5 * moments(centre).sd) << "noise grows towards the border";
    EXPECT_NEAR(moments(centre).mean, 0.0, 0.1 * expected) << "no bias on a plane";
  }
}

TEST(SynthTof, FlyingPixelShareAtAStepEdge) {
  const TofParams p;
  const TriangleMesh bg = make_quad(12, 12);
  TriangleMesh fg = make_quad(4, 12);
  for (auto& v : fg.vertices) v.x() -= 2.0f;  // camera-frame x < 0 after facing_plane's turn: left half
  const double zf = 1.0, zb = 1.5;
  RenderObject front = facing_plane(fg, zf, 0, 1);
  const RenderResult view = render_tof({front, facing_plane(bg, zb, 0, 2)}, p);
  Rng rng(8);
  const TofResult r = apply_tof_model(view, {0, 0.8, 0.8}, p, rng);
  double edge = 0, flying = 0;
  for (int v = 0; v < p.height; ++v) {
    for (int u = 1; u + 1 < p.width; ++u) {
      const double z = view.depth.at(u, v);
      const bool is_edge = std::abs(view.depth.at(u - 1, v) - z) > p.edge_jump_m ||
                           std::abs(view.depth.at(u + 1, v) - z) > p.edge_jump_m;
      if (!is_edge) {
        ASSERT_EQ(r.flying.at(u, v), 0) << u << "," << v;
        continue;
      }
      if (r.tof.at(u, v) == 0) continue;  // a hole (dropout)
      ++edge;
      if (r.flying.at(u, v)) {
        ++flying;
        // a z + (1 - a) z_nb with a in [0.1, 0.9], plus a few mm of noise
        EXPECT_GT(r.tof.at(u, v), zf + 0.1 * (zb - zf) - 0.01);
        EXPECT_LT(r.tof.at(u, v), zb - 0.1 * (zb - zf) + 0.01);
      }
    }
  }
  ASSERT_GT(edge, 600);  // both sides of the edge on every row
  EXPECT_NEAR(flying / edge, p.flying_share, 4 * std::sqrt(p.flying_share * (1 - p.flying_share) / edge));
}

TEST(SynthTof, MultipathLengthensDepthInConcaveCornersOnly) {
  const TofParams p;
  const TriangleMesh half = hinged_half();
  for (const bool concave : {true, false}) {
    const RenderResult view = render_tof(wedge(half, 1.2, concave), p);
    Rng rng(3);
    const TofResult r = apply_tof_model(view, {0, 0.8, 0.8}, p, rng);
    const int crease = static_cast<int>(std::lround(p.K.cx));  // the crease projects onto u = cx
    std::vector<double> near, far;
    for (int v = 100; v < 320; ++v) {
      for (int u = 100; u < 410; ++u) {
        if (r.tof.at(u, v) == 0 || r.flying.at(u, v)) continue;
        const double e = r.tof.at(u, v) - view.depth.at(u, v);
        if (std::abs(u - crease) <= 3) near.push_back(e);
        if (std::abs(u - crease) > p.multipath_radius_px + 2) far.push_back(e);
      }
    }
    ASSERT_GT(near.size(), 1000u);
    if (concave) {
      EXPECT_GT(moments(near).mean, 1.0e-3) << "concave corner: light arrives over two bounces";
    } else {
      EXPECT_NEAR(moments(near).mean, 0.0, 1.5e-4) << "convex edge: no multipath";
    }
    EXPECT_NEAR(moments(far).mean, 0.0, 1.5e-4) << "beyond the neighbourhood: no multipath";
  }
}

TEST(SynthTof, HolesFromDropoutDarkSurfacesRangeAndGrazingAngles) {
  TofParams p;
  p.dropout = 0.01;
  const TriangleMesh wall = make_quad(12, 12);
  Rng rng(12);
  {  // bright wall at 1 m: only the dropout
    const TofResult r = apply_tof_model(render_tof({facing_plane(wall, 1.0)}, p), {0, 0.8}, p, rng);
    double holes = 0;
    for (float z : r.tof.data) holes += z == 0;
    const double n = static_cast<double>(r.tof.size());
    EXPECT_NEAR(holes / n, p.dropout, 4 * std::sqrt(p.dropout * (1 - p.dropout) / n));
  }
  // Dark (amplitude below min_amplitude), too near, too far: nothing.
  for (const auto& [z, albedo] : {std::pair{1.0, 0.015}, std::pair{0.45, 0.8}, std::pair{4.6, 0.8}}) {
    const TofResult r = apply_tof_model(render_tof({facing_plane(wall, z)}, p), {0, albedo}, p, rng);
    for (float d : r.tof.data) ASSERT_EQ(d, 0.0f) << "z " << z << " albedo " << albedo;
  }
  // Grazing: hole probability rises linearly from 70 to 85 degrees.
  p.dropout = 0;
  const RenderResult view = render_tof({facing_plane(wall, 1.2, 77 * M_PI / 180)}, p);
  const TofResult r = apply_tof_model(view, {0, 0.8}, p, rng);
  double expected = 0, var = 0, holes = 0, n = 0;
  for (int v = 0; v < p.height; ++v) {
    for (int u = 0; u < p.width; ++u) {
      const double z = view.depth.at(u, v);
      if (z < 0.6 || z > 4.0) continue;
      const double theta = incidence(view, p, u, v), deg = theta * 180 / M_PI;
      const double r2 = backproject(p.K, u, v, z).squaredNorm();
      double q = std::clamp((deg - p.grazing_start_deg) / (p.grazing_end_deg - p.grazing_start_deg), 0.0, 1.0);
      if (0.8 * std::cos(theta) / r2 < p.min_amplitude) q = 1;  // too little light back as well
      expected += q, var += q * (1 - q), holes += r.tof.at(u, v) == 0, ++n;
    }
  }
  ASSERT_GT(var, 1000);
  EXPECT_NEAR(holes, expected, 4 * std::sqrt(var)) << "of " << n;
}

TEST(SynthTof, RegistrationReproducesTheColourDepth) {
  TofParams p;  // noise-free: the registration alone
  p.a0_mm = p.a1_mm = p.a2_mm = p.a3_mm = 0;
  p.dropout = p.flying_share = p.multipath_gain_m = p.quantum_m = 0;
  p.grazing_start_deg = 89, p.grazing_end_deg = 90;
  const Intrinsics K = ycbv_intrinsics();
  const TriangleMesh wall = make_quad(12, 12);
  for (const double tilt : {0.0, 0.5}) {
    const std::vector<RenderObject> scene{facing_plane(wall, 1.0, tilt)};
    Rng rng(1);
    const TofResult r = simulate_tof(scene, {0, 0.8}, K, 640, 480, p, rng);
    const RenderResult truth = render(scene, K, RasterParams{});
    std::size_t covered = 0;
    double worst = 0;
    for (std::size_t k = 0; k < truth.depth.size(); ++k) {
      if (r.registered.data[k] == 0) continue;
      ++covered;
      worst = std::max(worst, std::abs(static_cast<double>(r.registered.data[k] - truth.depth.data[k])));
    }
    EXPECT_EQ(covered, truth.depth.size()) << "tilt " << tilt;
    EXPECT_LT(worst, tilt == 0 ? 1e-6 : 3e-4) << "tilt " << tilt;
  }
}

TEST(SynthTof, RegistrationLeavesParallaxHolesBesideEdges) {
  TofParams p;
  p.dropout = p.flying_share = 0;
  const Intrinsics K = ycbv_intrinsics();
  const TriangleMesh bg = make_quad(12, 12), fg = make_quad(0.25, 12);
  RenderObject front = facing_plane(fg, 0.8, 0, 1);
  const std::vector<RenderObject> scene{front, facing_plane(bg, 1.2, 0, 2)};
  Rng rng(6);
  const TofResult r = simulate_tof(scene, {0, 0.8, 0.8}, K, 640, 480, p, rng);
  const RenderResult truth = render(scene, K, RasterParams{});
  // The depth camera sits at +x: left of the strip it cannot see f t (1/zf - 1/zb) px of background.
  const double expected = K.fx * p.position_m.x() * (1 / 0.8 - 1 / 1.2);
  std::vector<double> widths;
  for (int v = 40; v < 440; v += 5) {
    int edge = 0;
    while (truth.owner.at(edge, v) != 1) ++edge;
    int w = 0;
    for (int u = edge - 1; u >= 0 && r.registered.at(u, v) == 0; --u) ++w;
    widths.push_back(w);
  }
  EXPECT_NEAR(moments(widths).mean, expected, 2.0);
}
