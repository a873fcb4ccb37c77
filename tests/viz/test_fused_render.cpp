// The fused view: camera path and frustum lines, the loader of a `run --fuse` folder, and an
// offscreen render whose pixels show the objects and the path where the camera projects them.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/viz/camera.hpp"
#include "objrecon/viz/fused_scene.hpp"
#include "objrecon/viz/offscreen.hpp"
#include "temp_dir.hpp"

namespace objrecon::viz {
namespace {

const Intrinsics kK{300, 300, 160, 120, 0};

/// Cameras along +x in the first camera's frame, turning a little towards the objects.
std::vector<Eigen::Isometry3d> path(int n) {
  std::vector<Eigen::Isometry3d> t;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.05 * i, 0.0, 0.01 * i);
    T.linear() = Eigen::AngleAxisd(-0.05 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    t.push_back(T);
  }
  return t;
}

/// A filled cube of points of one colour (world = first camera frame).
VizObject block(std::uint16_t id, Eigen::Vector3f c, float half, Rgb8 col) {
  VizObject o;
  o.id = id;
  o.label = "#" + std::to_string(id);
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j)
      for (int k = -6; k <= 6; ++k) {
        ObjectPoint p;
        p.p = c + half / 6 * Eigen::Vector3f(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
        p.color = col;
        p.instance = id;
        o.kept.push_back(p);
      }
  o.centroid = c;
  return o;
}

TEST(VizFused, PathIsAStripToTheCurrentCameraWithItsFrustum) {
  const auto t = path(5);
  const auto lines = camera_path_lines(t, 3, kK, 320, 240);
  ASSERT_EQ(lines.size(), 3u + 8u);  // 3 path segments, 4 edges from the apex, 4 of the rectangle
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(lines[static_cast<std::size_t>(i)].a.isApprox(t[static_cast<std::size_t>(i)].translation().cast<float>()));
    EXPECT_TRUE(lines[static_cast<std::size_t>(i)].b.isApprox(t[static_cast<std::size_t>(i) + 1].translation().cast<float>()));
  }
  // Apex at camera 3; the far corners 8 cm ahead of it along its optical axis.
  EXPECT_TRUE(lines[3].a.isApprox(t[3].translation().cast<float>()));
  const Eigen::Vector3d corner = t[3].inverse() * lines[3].b.cast<double>();
  EXPECT_NEAR(corner.z(), 0.08, 1e-6);
  EXPECT_NEAR(corner.x(), -160 * 0.08 / 300, 1e-6);
  EXPECT_EQ(camera_path_lines(t, 99, kK, 320, 240).size(), 4u + 8u);  // clamped to the last pose
  EXPECT_TRUE(camera_path_lines({}, 0, kK, 320, 240).empty());
}

TEST(VizFused, LoadsARunFuseFolder) {
  testing::TempDir tmp;
  std::filesystem::create_directories(tmp / "objects");
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty float confidence\nend_header\n";
  for (int i = 0; i < 2; ++i) {
    const float f[3] = {0.1f * static_cast<float>(i), 0.2f, 0.8f}, n[4] = {0, 0, -1, 1};
    ply.append(reinterpret_cast<const char*>(f), 12);
    ply += std::string{static_cast<char>(200), static_cast<char>(10), static_cast<char>(20)};
    ply.append(reinterpret_cast<const char*>(n), 16);
  }
  io::write_bytes_atomic(tmp / "objects" / "7.ply", ply);
  io::write_text_atomic(tmp / "objects.json", R"({"objects": [{"id": 7, "class_id": 3, "class_name": "mug"}]})");
  io::write_text_atomic(tmp / "trajectory.txt", "# c\n0 0 0 0 0 0 0 1\n1 0.1 0 0 0 0 0 1\n2 0.2 0 0 0 0 0 1\n");
  io::write_text_atomic(tmp / "000000.json",
                        R"({"intrinsics": {"fx": 300, "fy": 300, "cx": 160, "cy": 120, "skew": 0}, "width": 320, "height": 240})");
  const VizScene s = load_fused_run(tmp.path());
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].id, 7);
  EXPECT_EQ(s.objects[0].label, "mug #7");
  ASSERT_EQ(s.objects[0].kept.size(), 2u);
  EXPECT_EQ(s.objects[0].kept[1].color, (Rgb8{200, 10, 20}));
  EXPECT_FLOAT_EQ(s.objects[0].kept[1].p.x(), 0.1f);
  EXPECT_EQ(s.objects[0].kept[1].instance, 7);
  EXPECT_EQ(s.lines.size(), 2u + 8u);
  EXPECT_EQ(s.frame_id, "2");
  EXPECT_EQ(load_fused_run(tmp.path(), 0).lines.size(), 8u);
  // A truncated PLY is an error naming the file.
  io::write_bytes_atomic(tmp / "objects" / "7.ply", ply.substr(0, ply.size() - 5));
  try {
    (void)load_fused_run(tmp.path());
    FAIL() << "no error";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("7.ply"), std::string::npos);
  }
}

/// Pixel of a sensor-frame point in a width x height render of `o` (no image panel).
Eigen::Vector2f pixel_of(const Eigen::Vector3f& p, const DrawOptions& o, int w, int h) {
  const float znear = std::max(0.01f, o.camera.distance * 0.05f);
  const Eigen::Matrix4f mvp = perspective(o.camera.fov_y_deg, static_cast<float>(w) / static_cast<float>(h), znear,
                                          o.camera.distance * 20 + 10) * o.camera.view();
  const Eigen::Vector3f q = to_world(p);
  const Eigen::Vector4f c = mvp * Eigen::Vector4f(q.x(), q.y(), q.z(), 1);
  return {(c.x() / c.w() + 1) * 0.5f * static_cast<float>(w), (1 - c.y() / c.w()) * 0.5f * static_cast<float>(h)};
}

bool colour_near(const ColorImage& img, const Eigen::Vector2f& px, Rgb8 c, int r) {
  for (int dv = -r; dv <= r; ++dv)
    for (int du = -r; du <= r; ++du) {
      const int u = static_cast<int>(std::floor(px.x())) + du, v = static_cast<int>(std::floor(px.y())) + dv;
      if (img.inside(u, v) && img.at(u, v) == c) return true;
    }
  return false;
}

TEST(VizFused, OffscreenShowsTheModelsAndTheCameraPathWhereTheyProject) {
  if (!offscreen_available()) GTEST_SKIP() << "built without OSMesa";
  VizScene s;
  s.intrinsics = kK;
  s.objects.push_back(block(1, {-0.05f, 0.0f, 0.8f}, 0.04f, {230, 40, 40}));
  s.objects.push_back(block(2, {0.15f, 0.02f, 0.75f}, 0.03f, {40, 220, 60}));
  const auto t = path(6);
  const PathStyle style;
  s.lines = camera_path_lines(t, 5, kK, 320, 240, style);
  const int W = 400, H = 300;
  DrawOptions o;
  o.show_image = false;
  o.labels = false;
  o.point_size_m = 0.01f;
  o.camera = fused_camera(s, static_cast<float>(W) / H);
  OffscreenRenderer r(W, H);
  const ColorImage img = r.render(s, o);
  // Everything is framed.
  for (const auto& l : s.lines)
    for (const Eigen::Vector3f& p : {l.a, l.b}) {
      const Eigen::Vector2f px = pixel_of(p, o, W, H);
      EXPECT_TRUE(px.x() >= 0 && px.x() < W && px.y() >= 0 && px.y() < H) << px.transpose();
    }
  // Each model's colour at its projected centre; the path's colour along each of its segments;
  // the frustum's at the middle of its apex edges.
  for (const auto& ob : s.objects)
    EXPECT_TRUE(colour_near(img, pixel_of(ob.centroid, o, W, H), ob.kept[0].color, 1)) << "object " << ob.id;
  std::size_t path_hits = 0, frustum_hits = 0;
  for (std::size_t i = 0; i < 5; ++i)
    for (const float f : {0.3f, 0.5f, 0.7f})
      path_hits += colour_near(img, pixel_of(s.lines[i].a + f * (s.lines[i].b - s.lines[i].a), o, W, H), style.path, 1);
  for (std::size_t i = 5; i < s.lines.size(); i += 2)
    frustum_hits += colour_near(img, pixel_of(0.5f * (s.lines[i].a + s.lines[i].b), o, W, H), style.frustum, 1);
  EXPECT_EQ(path_hits, 15u);
  EXPECT_EQ(frustum_hits, 4u);
  // Nowhere else: the far corner of the picture is background, and the path colour is rare.
  EXPECT_EQ(img.at(W - 2, H - 2), (Rgb8{28, 30, 36}));
  std::size_t path_px = 0;
  for (const auto& p : img.data) path_px += p == style.path;
  EXPECT_LT(path_px, static_cast<std::size_t>(W * H) / 50);
  EXPECT_GT(path_px, 20u);
}

}  // namespace
}  // namespace objrecon::viz
