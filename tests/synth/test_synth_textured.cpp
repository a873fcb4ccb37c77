// Blinn-Phong shading and UV texture lookup against analytic oracles; resting poses of
// analytic solids.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "objrecon/core/camera.hpp"
#include "objrecon/synth/frame.hpp"
#include "objrecon/synth/resting_poses.hpp"
#include "objrecon/synth/shading.hpp"
#include "objrecon/synth/shapes.hpp"

using namespace objrecon;
using namespace objrecon::synth;

namespace {

/// A unit square (side `s`) in z = 0 with UVs (0, 0) .. (1, 1) over it, facing +z.
TriangleMesh textured_square(double s) {
  TriangleMesh m;
  const float h = static_cast<float>(0.5 * s);
  m.vertices = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  m.face_uvs = m.faces;
  return m;
}

ColorImage random_texture(int w, int h, std::uint64_t seed) {
  Rng rng(seed);
  ColorImage t(w, h);
  for (auto& c : t.data) {
    c = {static_cast<std::uint8_t>(rng.uniform_int(0, 255)), static_cast<std::uint8_t>(rng.uniform_int(0, 255)),
         static_cast<std::uint8_t>(rng.uniform_int(0, 255))};
  }
  return t;
}

/// One object seen by an identity camera at 160 x 120 (a quarter of YCB-Video's intrinsics).
Scene one_object_scene(TriangleMesh mesh, const Eigen::Isometry3d& T_cam_obj, const Material& m) {
  Scene s;
  s.K = {1066.778 / 4, 1067.487 / 4, 312.9869 / 4, 241.3109 / 4, 0};
  s.width = 160, s.height = 120;
  s.shading = Shading::BlinnPhong;
  SceneObject o;
  o.mesh = std::move(mesh);
  o.T_world_obj = T_cam_obj;
  o.material = m;
  o.class_id = 1;
  o.class_name = "01_square";
  s.objects.push_back(std::move(o));
  s.T_cam_world = {Eigen::Isometry3d::Identity()};
  return s;
}

/// The square at 0.5 m, turned to face the camera, then tilted by `tilt` about the camera's y.
Eigen::Isometry3d tilted_pose(double tilt) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, 0.5);
  T.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()).toRotationMatrix() *
               Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}

Eigen::Vector3d ray_plane(const Intrinsics& K, int u, int v, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d r = pixel_ray(K, u, v), n = T.linear().col(2);
  return r * (n.dot(T.translation()) / n.dot(r));
}

}  // namespace

TEST(SynthTexture, BilinearLookupHitsTexelCentresAndBlendsBetweenThem) {
  const ColorImage t = random_texture(4, 2, 3);
  auto texel = [&](int i, int j) {
    const Rgb8 c = t.at(i, j);
    return Eigen::Vector3f(c.r, c.g, c.b);
  };
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 4; ++i) {  // texel (i, j) is centred at ((i + .5) / W, 1 - (j + .5) / H): v points up
      const float fi = static_cast<float>(i), fj = static_cast<float>(j);
      EXPECT_TRUE(sample_bilinear(t, (fi + 0.5f) / 4, 1 - (fj + 0.5f) / 2).isApprox(texel(i, j), 1e-6f));
    }
  }
  const Eigen::Vector3f mid = sample_bilinear(t, 1.0f / 4, 0.5f);  // between texels 0, 1 of both rows
  EXPECT_TRUE(mid.isApprox(0.25f * (texel(0, 0) + texel(1, 0) + texel(0, 1) + texel(1, 1)), 1e-5f));
  const Eigen::Vector3f q = sample_bilinear(t, (2 + 0.75f) / 4, 1 - 0.5f / 2);  // a quarter of the way to texel 3
  EXPECT_TRUE(q.isApprox(0.75f * texel(2, 0) + 0.25f * texel(3, 0), 1e-5f));
  EXPECT_TRUE(sample_bilinear(t, -3, 7).isApprox(texel(0, 0), 1e-6f)) << "clamped to the border texel";
  EXPECT_TRUE(sample_bilinear(t, 2, -1).isApprox(texel(3, 1), 1e-6f));
  EXPECT_THROW((void)sample_bilinear(ColorImage{}, 0.5f, 0.5f), std::invalid_argument);
}

TEST(SynthTexture, BarycentricCoordinatesReproduceThePoint) {
  const Eigen::Vector3d a(0.1, 0.2, 1), b(0.4, 0.1, 1.3), c(0.2, 0.5, 0.9);
  const Eigen::Vector3d w_true(0.2, 0.5, 0.3);
  const Eigen::Vector3d X = w_true[0] * a + w_true[1] * b + w_true[2] * c;
  EXPECT_TRUE(barycentric(a, b, c, X).isApprox(w_true, 1e-12));
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  EXPECT_TRUE(barycentric(a, b, c, X + 0.01 * n).isApprox(w_true, 1e-12)) << "projected onto the plane";
  EXPECT_EQ(barycentric(a, a, a, X), Eigen::Vector3d(1, 0, 0));
}

TEST(SynthTexture, RenderedColourIsTheTexelUnderTheSurfacePointPerspectiveCorrect) {
  // Ideal light: ambient 1, no directional light, no specular, gain 1, no noise -> colour =
  // albedo. The square is tilted by 55 degrees, so screen-space (affine) interpolation of the
  // UVs would be off by several texels; the oracle is the exact ray-plane intersection.
  const double side = 0.2;
  // 8 x 8 cells of 4 x 4 equal texels: inside a cell, away from its border, bilinear
  // interpolation returns the cell's colour exactly.
  const ColorImage cells = random_texture(8, 8, 11);
  ColorImage tex(32, 32);
  for (int j = 0; j < 32; ++j) {
    for (int i = 0; i < 32; ++i) tex.at(i, j) = cells.at(i / 4, j / 4);
  }
  Material m;
  m.texture = std::make_shared<const ColorImage>(tex);
  const Eigen::Isometry3d T = tilted_pose(55 * M_PI / 180);
  Scene s = one_object_scene(textured_square(side), T, m);
  s.lighting.ambient = {1, 1, 1};
  s.lighting.light = {0, 0, 0};
  s.lighting.noise_sigma = 0;
  SensorParams ideal;
  ideal.kind = SensorKind::Ideal;
  const SynthFrame f = render_frame(s, 0, ideal, 1);
  int covered = 0, at_centres = 0;
  for (int v = 0; v < s.height; ++v) {
    for (int u = 0; u < s.width; ++u) {
      if (f.label.at(u, v) != 1) continue;
      ++covered;
      const Eigen::Vector3d local = T.inverse() * ray_plane(s.K, u, v, T);
      const float tu = static_cast<float>(local.x() / side + 0.5), tv = static_cast<float>(local.y() / side + 0.5);
      const Eigen::Vector3f want = sample_bilinear(tex, tu, tv);
      const Rgb8 got = f.color.at(u, v);
      ASSERT_LE((Eigen::Vector3f(got.r, got.g, got.b) - want).cwiseAbs().maxCoeff(), 1.0f) << u << "," << v;
      // Inside a cell (texel coordinates more than 0.6 texel from its border): the cell's colour.
      const float x = tu * 32 - 0.5f, y = (1 - tv) * 32 - 0.5f;
      const float cx = std::fmod(x + 0.5f, 4.0f), cy = std::fmod(y + 0.5f, 4.0f);
      if (x > 0 && y > 0 && x < 31 && y < 31 && cx > 0.6f && cx < 3.4f && cy > 0.6f && cy < 3.4f) {
        ++at_centres;
        ASSERT_EQ(got, cells.at(static_cast<int>((x + 0.5f) / 4), static_cast<int>((y + 0.5f) / 4))) << u << "," << v;
      }
    }
  }
  EXPECT_GT(covered, 1500);
  EXPECT_GT(at_centres, 500);
}

TEST(SynthTexture, LambertPlusBlinnPhongSpecularOnAPlainPlane) {
  // c = gain 255 (albedo (ambient + light max(0, n.l)) + specular light max(0, n.h)^shininess).
  Material m;
  m.base = m.accent = {200, 100, 50};
  m.specular = 0.4;
  m.shininess = 20;
  const Eigen::Isometry3d T = tilted_pose(0.3);
  Scene s = one_object_scene(make_quad(0.3, 0.3), T, m);
  s.light_world = Eigen::Vector3d(0.2, -0.3, -1).normalized();  // from behind the camera, above
  s.lighting.ambient = {0.2, 0.25, 0.3};
  s.lighting.light = {0.7, 0.6, 0.5};
  s.lighting.gain = {1.1, 1.0, 0.9};
  s.lighting.noise_sigma = 0;
  SensorParams ideal;
  ideal.kind = SensorKind::Ideal;
  const SynthFrame f = render_frame(s, 0, ideal, 1);
  const Eigen::Vector3d albedo = Eigen::Vector3d(200, 100, 50) / 255;
  const Eigen::Vector3d l = s.light_world;
  Eigen::Vector3d n = T.linear().col(2);
  int checked = 0;
  double max_spec = 0;
  for (int v = 0; v < s.height; ++v) {
    for (int u = 0; u < s.width; ++u) {
      if (f.label.at(u, v) != 1) continue;
      const Eigen::Vector3d X = ray_plane(s.K, u, v, T);
      const Eigen::Vector3d nn = n.dot(X) > 0 ? -n : n;
      const double ndl = std::max(0.0, nn.dot(l));
      const double spec = m.specular * std::pow(std::max(0.0, nn.dot((l - X.normalized()).normalized())), m.shininess);
      max_spec = std::max(max_spec, spec);
      for (int c = 0; c < 3; ++c) {
        const Lighting& L = s.lighting;
        const double lin = albedo[c] * (L.ambient[c] + L.light[c] * ndl) + spec * L.light[c];
        const double want = std::clamp(255 * L.gain[c] * lin, 0.0, 255.0);
        const Rgb8 g = f.color.at(u, v);
        const double got = c == 0 ? g.r : c == 1 ? g.g : g.b;
        ASSERT_NEAR(got, want, 0.51) << u << "," << v << " channel " << c;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_GT(max_spec, 0.1) << "the highlight is in view";
}

TEST(SynthRestingPoses, HullAndInsideDistance) {
  const std::vector<Eigen::Vector2d> hull =
      convex_hull_2d({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}, {1, 1}});
  ASSERT_EQ(hull.size(), 4u) << "interior, collinear and duplicate points are dropped";
  EXPECT_NEAR(inside_distance(hull, {0.5, 0.5}), 0.5, 1e-12);
  EXPECT_NEAR(inside_distance(hull, {0.9, 0.5}), 0.1, 1e-12);
  EXPECT_NEAR(inside_distance(hull, {1.3, 0.5}), -0.3, 1e-12);
  EXPECT_NEAR(inside_distance(hull, {2, 2}), -std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(inside_distance(convex_hull_2d({{0, 0}, {2, 0}}), {1, 1}), -1, 1e-12) << "a segment";
}

TEST(SynthRestingPoses, BoxRestsOnItsFacesLargestFacesMostOften) {
  const TriangleMesh box = make_box(0.1, 0.2, 0.3);  // x, y, z; base on z = 0
  EXPECT_TRUE(centre_of_mass(box).isApprox(Eigen::Vector3d(0, 0, 0.15), 1e-6));
  const std::vector<RestingPose> rests = resting_poses(box);
  ASSERT_GE(rests.size(), static_cast<std::size_t>(0.95 * RestingPoseParams{}.drops)) << "nearly every drop settles";
  std::map<int, int> count;  // by axis of the down direction
  for (const auto& r : rests) {
    int axis = 0;
    r.down.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(std::abs(r.down[axis]), 1.0, 1e-9) << "rests on a face, down = a face normal";
    ++count[axis];
    EXPECT_TRUE((r.R * r.down).isApprox(-Eigen::Vector3d::UnitZ(), 1e-9));
    const Eigen::Vector3d com = r.R * centre_of_mass(box);
    EXPECT_GE(inside_distance(support_polygon(box, r.R, 0.001), com.head<2>()), 0.0);
  }
  // Faces of 0.2 x 0.3 (normal x) > 0.1 x 0.3 (y) > 0.1 x 0.2 (z, the highest centre of mass).
  EXPECT_GT(count[0], count[1]);
  EXPECT_GT(count[1], count[2]);
  EXPECT_GT(count[2], 0);
}

TEST(SynthRestingPoses, CanStandsOrLiesAndALeaningPrismNeverStandsOnItsBase) {
  const TriangleMesh can = make_can(0.04, 0.2);
  int standing = 0, lying = 0;
  for (const auto& r : resting_poses(can)) {
    if (std::abs(r.down.z()) > 0.999) ++standing;
    if (std::abs(r.down.z()) < 0.05) ++lying;
  }
  EXPECT_GT(standing, 0);
  EXPECT_GT(lying, standing) << "a tall can lands on its side more often";
  // A 2 x 2 cm column leaning 0.1 m over 0.2 m: its centre of mass is 5 cm beside its base.
  TriangleMesh prism = make_box(0.02, 0.02, 0.2);
  for (auto& v : prism.vertices) v.x() += 0.5f * v.z();
  const std::vector<RestingPose> rests = resting_poses(prism);
  ASSERT_FALSE(rests.empty());
  for (const auto& r : rests) {
    EXPECT_LT(-r.down.z(), 0.99) << "the base cannot carry it";
    const Eigen::Vector3d com = r.R * centre_of_mass(prism);
    EXPECT_GE(inside_distance(support_polygon(prism, r.R, 0.001), com.head<2>()), 0.0);
  }
  RestingPoseParams bad;
  bad.contact_tol_m = 0;
  EXPECT_THROW((void)resting_poses(can, bad), std::invalid_argument);
  EXPECT_THROW((void)centre_of_mass(TriangleMesh{}), std::invalid_argument);
}

TEST(SynthTexture, ShadowOfAPlateOnAPlaneFollowsTheLightDirection) {
  // A wall facing the camera at z = 0.8 m and a 5 x 5 cm plate 10 cm in front of it (camera
  // frame = world). Light towards (0.5, 0, -1): the shadow is the plate moved by -5 cm in x.
  Material wall_m, plate_m;
  wall_m.base = wall_m.accent = {180, 160, 140};
  plate_m.base = plate_m.accent = {60, 60, 60};
  Scene s = one_object_scene(make_quad(0.4, 0.4), tilted_pose(0), wall_m);
  s.objects[0].T_world_obj.translation().z() = 0.8;
  s.objects[0].casts_shadow = false;
  SceneObject plate;
  plate.mesh = make_box(0.05, 0.05, 0.01);
  plate.T_world_obj = Eigen::Translation3d(0.03, 0, 0.69) * Eigen::Isometry3d::Identity();  // z 0.69 .. 0.70
  plate.material = plate_m;
  s.objects.push_back(plate);
  s.light_world = Eigen::Vector3d(0.5, 0, -1).normalized();
  s.lighting.ambient = {0.3, 0.3, 0.3};
  s.lighting.light = {0.6, 0.6, 0.6};
  s.lighting.shadow = 1;
  s.lighting.noise_sigma = 0;
  SensorParams ideal;
  ideal.kind = SensorKind::Ideal;
  const SynthFrame f = render_frame(s, 0, ideal, 1);
  const Eigen::Vector3d l = s.light_world;
  const double ndl = -l.z();  // the wall faces -z
  int shadowed = 0, lit = 0;
  for (int v = 0; v < s.height; ++v) {
    for (int u = 0; u < s.width; ++u) {
      if (f.label.at(u, v) != 1) continue;
      const Eigen::Vector3d r = pixel_ray(s.K, u, v);
      const Eigen::Vector3d X = r * (0.8 / r.z());
      const Eigen::Vector3d P = X + ((0.695 - X.z()) / l.z()) * l;  // towards the light, mid-plate depth
      const double out = std::max(std::abs(P.x() - 0.03), std::abs(P.y())) - 0.025;  // > 0 beside the plate
      const double want_f = out < -0.005 ? 0.3 : out > 0.005 ? 0.3 + 0.6 * ndl : -1;
      if (want_f < 0) continue;  // near the shadow's edge
      (want_f < 0.31 ? shadowed : lit)++;
      ASSERT_NEAR(f.color.at(u, v).r, 180 * want_f, 0.51) << u << "," << v;
    }
  }
  EXPECT_GT(shadowed, 120);  // a 4 x 4 cm core at 0.8 m: about 13 x 13 px
  EXPECT_GT(lit, 5000);
}

TEST(SynthTexture, ToneCurveAndBlurOfAFlatColour) {
  Material m;
  m.base = m.accent = {200, 100, 40};
  Scene s = one_object_scene(make_quad(1.0, 1.0), tilted_pose(0), m);  // fills the image
  s.lighting.ambient = {1, 1, 1};
  s.lighting.light = {0, 0, 0};
  s.lighting.noise_sigma = 0;
  s.lighting.gamma = 1.25;
  s.lighting.blur_sigma_px = 1.0;  // a flat image stays flat
  SensorParams ideal;
  ideal.kind = SensorKind::Ideal;
  const SynthFrame f = render_frame(s, 0, ideal, 1);
  for (const Rgb8& c : f.color.data) {
    ASSERT_NEAR(c.r, 255 * std::pow(200 / 255.0, 1 / 1.25), 0.6);
    ASSERT_NEAR(c.g, 255 * std::pow(100 / 255.0, 1 / 1.25), 0.6);
    ASSERT_NEAR(c.b, 255 * std::pow(40 / 255.0, 1 / 1.25), 0.6);
  }
}
