// Headless rendering: camera maths against hand-computed values, and a golden image of a fixed
// synthetic reconstruction (three coloured cubes of points).
//
// Regenerate the golden image after an intended change of the drawing code:
//   OBJRECON_UPDATE_GOLDEN=1 build-viz/tests/viz/test_viz_render --gtest_filter='*Golden*'
// then look at tests/viz/golden/cubes.png and commit it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/viz/camera.hpp"
#include "objrecon/viz/font.hpp"
#include "objrecon/viz/offscreen.hpp"
#ifdef OBJRECON_VIZ_HAVE_GLFW
#include "objrecon/viz/viewer.hpp"
#endif

namespace objrecon::viz {
namespace {

TEST(VizScene, MasksAreTintedAndOutlinedOverTheImageOthersUntouched) {
  VizScene s;
  s.image = ColorImage(8, 8);
  for (auto& p : s.image.data) p = {100, 100, 100};
  s.masks = LabelImage(8, 8, 0);
  for (int v = 2; v < 7; ++v)
    for (int u = 2; u < 7; ++u) s.masks.at(u, v) = 3;
  const ColorImage out = masks_over_image(s);
  const Rgb8 c = instance_color(3);
  EXPECT_EQ(out.at(0, 0), (Rgb8{100, 100, 100}));  // outside every mask
  EXPECT_EQ(out.at(2, 2), c);                       // the outline: the instance colour
  const Rgb8 in = out.at(4, 4);                     // inside: half and half
  EXPECT_NEAR(in.r, (100 + c.r) / 2.0, 1.0);
  EXPECT_NEAR(in.g, (100 + c.g) / 2.0, 1.0);
  s.masks = LabelImage(4, 4, 3);  // masks of another size are ignored
  EXPECT_EQ(masks_over_image(s).at(4, 4), (Rgb8{100, 100, 100}));
}

TEST(VizScene, PointSizeFollowsTheMedianDepthOfTheKeptPoints) {
  VizScene s;
  EXPECT_FLOAT_EQ(point_size_for(s, 0.007f), 0.007f);  // no intrinsics
  s.intrinsics = {500.0, 500.0, 320.0, 240.0, 0.0};
  EXPECT_FLOAT_EQ(point_size_for(s, 0.007f), 0.007f);  // no points
  VizObject o;
  for (const float z : {1.0f, 2.0f, 9.0f}) {
    ObjectPoint p;
    p.p = {0.0f, 0.0f, z};
    o.kept.push_back(p);
  }
  s.objects.push_back(o);
  EXPECT_NEAR(point_size_for(s), 2.6 * 2.0 / 500.0, 1e-6);  // the median depth, 2.6 pixels
}

const std::filesystem::path kGolden = std::filesystem::path(OBJRECON_VIZ_GOLDEN_DIR) / "cubes.png";

VizObject cube(std::uint16_t id, const std::string& label, Eigen::Vector3f c, float half, Rgb8 col) {
  VizObject o;
  o.id = id;
  o.label = label;
  const int n = 12;
  auto t = [](int a) { return 2.0f * static_cast<float>(a) / static_cast<float>(n - 1) - 1; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        if (i != 0 && i != n - 1 && j != 0 && j != n - 1 && k != 0 && k != n - 1) continue;  // surface only
        ObjectPoint p;
        p.p = c + half * Eigen::Vector3f(t(i), t(j), t(k));
        // Shade by face so the depth order shows.
        const auto shade = static_cast<std::uint8_t>(150 + 8 * (i + j) % 100);
        p.color = Rgb8{static_cast<std::uint8_t>(col.r * shade / 255), static_cast<std::uint8_t>(col.g * shade / 255),
                       static_cast<std::uint8_t>(col.b * shade / 255)};
        p.instance = id;
        o.kept.push_back(p);
      }
  ObjectPoint out;  // One outlier per cube, above it.
  out.p = c + Eigen::Vector3f(0, -2.5f * half, 0);
  out.instance = id;
  o.dropped.push_back(out);
  o.centroid = centroid_of(o.kept);
  return o;
}

VizScene cubes_scene() {
  VizScene s;
  s.frame_id = "cubes";
  s.intrinsics = Intrinsics{320, 320, 160, 120, 0};
  s.image = ColorImage(320, 240, Rgb8{40, 90, 160});
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u)
      if ((u / 40 + v / 40) % 2 == 0) s.image.at(u, v) = Rgb8{220, 220, 220};
  s.objects.push_back(cube(1, "red_box", {-0.12f, 0.02f, 0.80f}, 0.05f, {255, 60, 60}));
  s.objects.push_back(cube(2, "green", {0.00f, 0.00f, 0.95f}, 0.06f, {60, 255, 60}));
  s.objects.push_back(cube(3, "blue_can", {0.13f, -0.02f, 0.75f}, 0.04f, {80, 120, 255}));
  return s;
}

TEST(VizCamera, LookAtMapsEyeToOriginAndTargetToMinusZ) {
  const Eigen::Vector3f eye(1, 2, 3), target(1, 2, -2);
  const Eigen::Matrix4f v = look_at(eye, target, {0, 1, 0});
  const Eigen::Vector4f e = v * Eigen::Vector4f(1, 2, 3, 1), t = v * Eigen::Vector4f(1, 2, -2, 1);
  EXPECT_NEAR(e.head<3>().norm(), 0.0f, 1e-5f);
  EXPECT_NEAR(t.x(), 0.0f, 1e-5f);
  EXPECT_NEAR(t.y(), 0.0f, 1e-5f);
  EXPECT_NEAR(t.z(), -5.0f, 1e-5f);
}

TEST(VizCamera, FrontViewSitsAtTheSensorAndUsesItsFieldOfView) {
  const VizScene s = cubes_scene();
  const OrbitCamera c = camera_for(ViewKind::Front, s);
  EXPECT_NEAR(c.eye().norm(), 0.0f, 1e-4f);
  EXPECT_NEAR(c.fov_y_deg, 2 * std::atan(120.0 / 320.0) * 180 / M_PI, 1e-3);
  const OrbitCamera top = camera_for(ViewKind::Top, s);
  EXPECT_GT(top.eye().y(), top.target.y() + 0.9f * top.distance);  // above, looking down
  EXPECT_THROW((void)parse_view_kind("side"), std::invalid_argument);
}

TEST(VizFont, GlyphsHaveTheirPixels) {
  EXPECT_EQ(text_pixels("I").size(), 11u);  // 3 + 5 + 3
  EXPECT_EQ(text_pixels(" ").size(), 0u);
  EXPECT_EQ(text_pixels("a").size(), text_pixels("A").size());
  EXPECT_EQ(text_width("AB", 2), 22);
}

TEST(VizPosterize, KeepsTheTopBitsAtTheirMidpoint) {
  ColorImage img(2, 1);
  img.at(0, 0) = Rgb8{0, 255, 100};
  img.at(1, 0) = Rgb8{15, 16, 31};
  const ColorImage q = posterize(img, 4);
  EXPECT_EQ(q.at(0, 0), (Rgb8{8, 248, 104}));
  EXPECT_EQ(q.at(1, 0), (Rgb8{8, 24, 24}));
  EXPECT_EQ(posterize(img, 8).data, img.data);
  EXPECT_THROW((void)posterize(img, 0), std::invalid_argument);
}

TEST(VizOffscreen, FrontViewPutsEachCubeWhereTheCameraSeesIt) {
  if (!offscreen_available()) GTEST_SKIP() << "built without OSMesa";
  VizScene s = cubes_scene();
  OffscreenRenderer r(320, 240);
  DrawOptions o;
  o.camera = camera_for(ViewKind::Front, s);
  o.show_image = false;
  o.labels = false;
  o.colors = ColorMode::Instance;
  o.point_size_m = 0.012f;  // wider than the 9 mm lattice: closed faces
  const ColorImage img = r.render(s, o);
  // The front view reproduces the sensor: each centroid projects with Eq. (1) onto its cube.
  for (const auto& ob : s.objects) {
    const int u = static_cast<int>(std::lround(s.intrinsics.fx * ob.centroid.x() / ob.centroid.z() + 160));
    const int v = static_cast<int>(std::lround(s.intrinsics.fy * ob.centroid.y() / ob.centroid.z() + 120));
    ASSERT_TRUE(img.inside(u, v));
    EXPECT_EQ(img.at(u, v), instance_color(ob.id)) << ob.label << " at " << u << "," << v;
  }
  EXPECT_EQ(img.at(2, 2), (Rgb8{28, 30, 36}));  // background
}

TEST(VizOffscreen, GoldenImage) {
  if (!offscreen_available()) GTEST_SKIP() << "built without OSMesa";
  const VizScene s = cubes_scene();
  OffscreenRenderer r(640, 240);
  DrawOptions o;
  o.camera = camera_for(ViewKind::Orbit, s);
  o.overlay = {"FRAME CUBES", "ORBIT VIEW"};
  const ColorImage img = r.render(s, o);
  if (std::getenv("OBJRECON_UPDATE_GOLDEN") != nullptr) {
    io::write_color_png(kGolden, img);
    GTEST_SKIP() << "golden image rewritten: " << kGolden;
  }
  const ColorImage ref = io::read_color(kGolden);
  ASSERT_TRUE(ref.same_size(img)) << "golden " << ref.width << "x" << ref.height;
  // Software rasterisers of other Mesa versions may round a splat edge differently: allow a
  // per-channel tolerance, and a small share of pixels beyond it.
  const int tol = 24;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < img.size(); ++i) {
    const Rgb8 a = img.data[i], b = ref.data[i];
    if (std::abs(a.r - b.r) > tol || std::abs(a.g - b.g) > tol || std::abs(a.b - b.b) > tol) ++differ;
  }
  const double share = static_cast<double>(differ) / static_cast<double>(img.size());
  EXPECT_LT(share, 0.01) << differ << " pixels differ from " << kGolden
                         << " (OBJRECON_UPDATE_GOLDEN=1 rewrites it; see the top of this file)";
  // The picture is not blank: the cubes and the image panel are there.
  std::size_t lit = 0;
  for (const auto& p : img.data) lit += (p.r > 100 || p.g > 100 || p.b > 100) ? 1 : 0;
  EXPECT_GT(lit, img.size() / 10);
}

#ifdef OBJRECON_VIZ_HAVE_GLFW
TEST(VizExport, WritesOnePlyPerObjectWithItsPoints) {
  const auto dir = std::filesystem::temp_directory_path() / "objrecon_test_viz_export";
  std::filesystem::remove_all(dir);
  const VizScene s = cubes_scene();
  EXPECT_EQ(export_objects(s, dir), 3u);
  for (const auto& o : s.objects) {
    const auto pts = io::read_ply(dir / ("cubes-" + std::to_string(o.id) + "-" + o.label + ".ply"));
    ASSERT_EQ(pts.size(), o.kept.size());
    for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(pts[i].p, o.kept[i].p);
  }
  std::filesystem::remove_all(dir);
}
#endif

}  // namespace
}  // namespace objrecon::viz
