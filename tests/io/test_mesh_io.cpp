// OBJ reading (fixtures and a real YCB model) and core's transformed().
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "io_fixtures.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "test_data.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;
using objrecon::testing::io_error;
using objrecon::testing::TempDir;
using objrecon::testing::write_bytes;

TEST(ReadObj, CornerFormsNegativeIndicesAndFans) {
  TempDir tmp;
  write_bytes(tmp / "m.obj",
              "# fixture\n"
              "mtllib x.mtl\n"
              "v 0 0 0\n"
              "v 1 0 0\n"
              "v 1 1 0\n"
              "v 0 1 0\n"
              "vt 0 0\n"
              "vn 0 0 1\n"
              "f 1/1/1 2/1/1 3/1/1\n"  // a/b/c
              "f 1//1 3//1 4//1\n"     // a//c
              "f 4 3 2 1\n"            // quad -> fan (4 3 2), (4 2 1)
              "v 2 0 0.5 1.0\n"        // with w
              "v 2 1 0.5\r\n"          // CRLF
              "f -2 -1 -4   # trailing comment\n"
              "f 1/2 2/2 6/2 5/2 3/2\n");  // a/b pentagon -> 3 triangles
  const TriangleMesh m = read_obj(tmp / "m.obj");
  ASSERT_EQ(m.vertices.size(), 6u);
  EXPECT_EQ(m.vertices[4], Eigen::Vector3f(2, 0, 0.5f));
  EXPECT_EQ(m.vertices[5], Eigen::Vector3f(2, 1, 0.5f));
  const std::vector<Eigen::Vector3i> expected = {{0, 1, 2}, {0, 2, 3}, {3, 2, 1}, {3, 1, 0},
                                                 {4, 5, 2}, {0, 1, 5}, {0, 5, 4}, {0, 4, 2}};
  ASSERT_EQ(m.faces.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(m.faces[i], expected[i]) << "face " << i;
}

TEST(ReadObj, TextureCoordinatesPerFaceCorner) {
  TempDir tmp;
  write_bytes(tmp / "uv.obj",
              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
              "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1 0\nvt 0.25 0.75\n"  // vt with an optional w
              "f 1/1/1 2/2/1 3/3/1\n"
              "f 4/5 3/3 2/-4 1/-5\n");  // quad -> fan; negative vt indices count back
  const TriangleMesh m = read_obj(tmp / "uv.obj");
  ASSERT_TRUE(m.has_uvs());
  ASSERT_EQ(m.uvs.size(), 5u);
  EXPECT_EQ(m.uvs[4], Eigen::Vector2f(0.25f, 0.75f));
  const std::vector<Eigen::Vector3i> faces = {{0, 1, 2}, {3, 2, 1}, {3, 1, 0}};
  const std::vector<Eigen::Vector3i> uv_faces = {{0, 1, 2}, {4, 2, 1}, {4, 1, 0}};
  EXPECT_EQ(m.faces, faces);
  EXPECT_EQ(m.face_uvs, uv_faces);
  EXPECT_EQ(transformed(m, Eigen::Isometry3d::Identity()).face_uvs, uv_faces) << "transformed keeps the UVs";
  // A corner without a texture index: no UVs at all (the geometry is still read).
  write_bytes(tmp / "mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 1 2 3\n");
  const TriangleMesh mixed = read_obj(tmp / "mixed.obj");
  EXPECT_EQ(mixed.faces.size(), 2u);
  EXPECT_FALSE(mixed.has_uvs());
  EXPECT_TRUE(mixed.uvs.empty());
  write_bytes(tmp / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n");
  EXPECT_CONTAINS(io_error([&] { (void)read_obj(tmp / "bad.obj"); }), ":5: texture index 2 is beyond the 1 texture");
  write_bytes(tmp / "bad2.obj", "v 0 0 0\nvt 0 x\n");
  EXPECT_CONTAINS(io_error([&] { (void)read_obj(tmp / "bad2.obj"); }), ":2: bad texture coordinate 'x'");
}

TEST(ReadObj, RealTexturedModelHasAUvPerCorner) {
  OBJRECON_REQUIRE_DATA("ycbv/models-textured/003_cracker_box/textured.obj");
  const TriangleMesh m = read_obj(objrecon::testing::data_dir() / "ycbv/models-textured/003_cracker_box/textured.obj");
  EXPECT_EQ(m.vertices.size(), 8194u);  // the file's header
  EXPECT_EQ(m.faces.size(), 16384u);
  ASSERT_TRUE(m.has_uvs());
  EXPECT_EQ(m.uvs.size(), 8411u);  // grep -c '^vt '
  for (const auto& f : m.face_uvs) ASSERT_TRUE((f.array() >= 0).all() && (f.array() < 8411).all());
}

TEST(ReadObj, ForwardReferenceWithinFileIsAllowed) {
  TempDir tmp;
  write_bytes(tmp / "f.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_EQ(read_obj(tmp / "f.obj").faces.size(), 1u);
}

TEST(ReadObj, RejectsBadInputNamingFileAndLine) {
  TempDir tmp;
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "face index 4 is beyond the 3 vertices"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4: face index 0"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 -4 2\n", ":4: relative face index -4"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", ":4: face with 2 corners"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n", ":4: bad face corner 'x'"},
      {"v 0 0 0\nv 1 zero 0\n", ":2: bad vertex coordinate 'zero'"},
      {"v 0 0\n", ":1: bad vertex coordinate ''"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"},
      {"", "no faces"},
  };
  for (const Case& c : cases) {
    const fs::path p = tmp / "bad.obj";
    write_bytes(p, c.text);
    const std::string m = io_error([&] { (void)read_obj(p); });
    EXPECT_CONTAINS(m, p.string());
    EXPECT_CONTAINS(m, c.message);
  }
  EXPECT_CONTAINS(io_error([&] { (void)read_obj(tmp / "none.obj"); }), "does not exist");
}

/// Oracle for the real model: counts by plain line scanning (what `grep -c '^v '` gives).
std::pair<std::size_t, std::size_t> count_v_f(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::size_t v = 0, f = 0;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) ++v;
    if (line.rfind("f ", 0) == 0) {
      std::istringstream ls(line.substr(2));
      std::size_t corners = 0;
      for (std::string t; ls >> t;) ++corners;
      f += corners - 2;
    }
  }
  return {v, f};
}

TEST(ReadObj, RealMasterChefCanHasCanDimensions) {
  OBJRECON_REQUIRE_DATA("ycbv/models/002_master_chef_can/textured_simple.obj");
  const fs::path p =
      objrecon::testing::data_dir() / "ycbv/models/002_master_chef_can/textured_simple.obj";
  const TriangleMesh m = read_obj(p);
  const auto [nv, nf] = count_v_f(p);
  EXPECT_EQ(m.vertices.size(), nv);
  EXPECT_EQ(m.faces.size(), nf);
  EXPECT_EQ(nv, 7678u);  // also stated in the file's Meshlab header
  EXPECT_EQ(nf, 15728u);
  Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
  for (const auto& v : m.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3f dims = hi - lo;
  // A can ~10.2 cm in diameter and ~14 cm tall (its axis is z in the model frame).
  EXPECT_NEAR(dims.x(), 0.102, 0.01);
  EXPECT_NEAR(dims.y(), 0.102, 0.01);
  EXPECT_NEAR(dims.z(), 0.140, 0.01);
  for (const auto& f : m.faces) {
    ASSERT_TRUE((f.array() >= 0).all() && (f.array() < static_cast<int>(nv)).all());
  }
}

TEST(Transformed, MapsEveryVertexAndKeepsFaces) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.5, -1, 2);
  const TriangleMesh t = transformed(m, T);
  EXPECT_EQ(t.faces, m.faces);
  ASSERT_EQ(t.vertices.size(), 4u);
  // Rz(90): (x, y, z) -> (-y, x, z), then + (0.5, -1, 2).
  EXPECT_TRUE(t.vertices[0].isApprox(Eigen::Vector3f(0.5f, -1, 2)));
  EXPECT_TRUE(t.vertices[1].isApprox(Eigen::Vector3f(0.5f, 0, 2)));
  EXPECT_TRUE(t.vertices[2].isApprox(Eigen::Vector3f(-1.5f, -1, 2)));
  EXPECT_TRUE(t.vertices[3].isApprox(Eigen::Vector3f(0.5f, -1, 5)));
  EXPECT_TRUE(transformed(TriangleMesh{}, T).vertices.empty());
}

}  // namespace
}  // namespace objrecon::io
