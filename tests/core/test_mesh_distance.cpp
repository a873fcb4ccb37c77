// Point-to-mesh distance: BVH queries vs brute force over all triangles with an independent kernel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "eval/mesh_fixtures.hpp"
#include "objrecon/core/mesh_distance.hpp"

namespace objrecon {
namespace {

/// Independent oracle: the nearest of the in-plane projection (when it falls inside) and the
/// three edge projections.
double oracle_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c) {
  auto seg = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
    const Eigen::Vector3d d = e - s;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - s).dot(d) / l2, 0.0, 1.0) : 0.0;
    return (s + t * d - p).norm();
  };
  double best = std::min({seg(a, b), seg(b, c), seg(c, a)});
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (n.squaredNorm() > 0) {
    const Eigen::Vector3d x = p - n * (n.dot(p - a) / n.squaredNorm());
    const double w0 = (b - x).cross(c - x).dot(n), w1 = (c - x).cross(a - x).dot(n),
                 w2 = (a - x).cross(b - x).dot(n);
    if (w0 >= 0 && w1 >= 0 && w2 >= 0) best = std::min(best, (x - p).norm());
  }
  return best;
}

double brute_force(const TriangleMesh& m, const Eigen::Isometry3d& T, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : m.faces) {
    best = std::min(best, oracle_triangle_distance(q, T * m.vertices[f[0]].cast<double>(),
                                                   T * m.vertices[f[1]].cast<double>(),
                                                   T * m.vertices[f[2]].cast<double>()));
  }
  return best;
}

TriangleMesh random_soup(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<float> pos(-0.1f, 0.1f), off(-0.02f, 0.02f);
  TriangleMesh m;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f c(pos(rng), pos(rng), pos(rng));
    for (int k = 0; k < 3; ++k) m.vertices.push_back(c + Eigen::Vector3f(off(rng), off(rng), off(rng)));
    m.faces.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
  }
  return m;
}

std::vector<Eigen::Vector3d> random_queries(std::mt19937_64& rng, int n, double extent) {
  std::uniform_real_distribution<double> d(-extent, extent);
  std::vector<Eigen::Vector3d> q;
  for (int i = 0; i < n; ++i) q.emplace_back(d(rng), d(rng), d(rng));
  return q;
}

TEST(MeshDistance, ClosestPointOnTriangleMatchesOracleAndLiesOnTriangle) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int it = 0; it < 20000; ++it) {
    const Eigen::Vector3d a(d(rng), d(rng), d(rng)), b(d(rng), d(rng), d(rng)), c(d(rng), d(rng), d(rng));
    const Eigen::Vector3d p(2 * d(rng), 2 * d(rng), 2 * d(rng));
    const Eigen::Vector3d x = closest_point_on_triangle(p, a, b, c);
    ASSERT_NEAR((x - p).norm(), oracle_triangle_distance(p, a, b, c), 1e-12);
    ASSERT_NEAR(oracle_triangle_distance(x, a, b, c), 0.0, 1e-12);  // on the triangle
  }
}

TEST(MeshDistance, DegenerateTrianglesUseTheirEdges) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(2, 0, 0);  // collinear
  EXPECT_NEAR((closest_point_on_triangle({0.5, 1, 0}, a, b, c) - Eigen::Vector3d(0.5, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((closest_point_on_triangle({3, 0, 4}, a, b, c) - c).norm(), 0, 1e-15);
  EXPECT_NEAR((closest_point_on_triangle({3, 0, 4}, a, a, a) - a).norm(), 0, 1e-15);
}

TEST(MeshDistance, AnalyticDistancesToABox) {
  const TriangleMesh box = testing::box_mesh(0.2, 0.4, 0.6);
  const MeshDistance md(box);  // float vertices: exact up to ~1e-8
  EXPECT_NEAR(md.distance({0, 0, 0}), 0.1, 1e-7);       // inside: nearest face at x = 0.1
  EXPECT_NEAR(md.distance({0.3, 0, 0}), 0.2, 1e-7);     // off a face
  EXPECT_NEAR(md.distance({0.4, 0.5, 0}), std::hypot(0.3, 0.3), 1e-7);  // off an edge
  EXPECT_NEAR(md.distance({0.1, 0.2, 0.3}), 0.0, 1e-7); // a corner
  const ClosestPoint cp = md.closest({0, 0, 1.3});
  EXPECT_NEAR((cp.point - Eigen::Vector3d(0, 0, 0.3)).norm(), 0, 1e-7);
  ASSERT_GE(cp.face, 0);
  EXPECT_TRUE(cp.face == 2 || cp.face == 3);  // the z = +0.3 quad of box_mesh
}

TEST(MeshDistance, BvhEqualsBruteForceOnRandomQueries) {
  std::mt19937_64 rng(2024);
  const TriangleMesh soup = random_soup(rng, 3000);
  const TriangleMesh sphere = testing::uv_sphere(0.07, 40, 80);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1, -0.2, 0.8);
  for (const TriangleMesh* m : {&soup, &sphere}) {
    for (int leaf : {1, 4, 16}) {
      MeshDistanceParams p;
      p.leaf_size = leaf;
      const MeshDistance md(*m, T, p);
      EXPECT_EQ(md.num_faces(), m->faces.size());
      auto queries = random_queries(rng, 400, 0.3);
      for (auto& q : queries) q = T * q;
      for (const auto& q : queries) {
        const ClosestPoint cp = md.closest(q);
        ASSERT_NEAR(cp.distance, brute_force(*m, T, q), 1e-9);
        ASSERT_NEAR((cp.point - q).norm(), cp.distance, 1e-12);
        const auto& f = m->faces[cp.face];
        ASSERT_NEAR(oracle_triangle_distance(cp.point, T * m->vertices[f[0]].cast<double>(),
                                             T * m->vertices[f[1]].cast<double>(),
                                             T * m->vertices[f[2]].cast<double>()),
                    0.0, 1e-12);
      }
    }
  }
}

TEST(MeshDistance, VerticesAreAtZeroAndThreadsGiveTheSameAnswer) {
  std::mt19937_64 rng(5);
  const TriangleMesh sphere = testing::uv_sphere(0.05, 30, 60);
  std::vector<Eigen::Vector3d> q;
  for (const auto& v : sphere.vertices) q.push_back(v.cast<double>());
  for (const auto& x : random_queries(rng, 3000, 0.1)) q.push_back(x);
  MeshDistanceParams p1, p2;
  p2.threads = 2;
  const std::vector<double> d1 = MeshDistance(sphere, Eigen::Isometry3d::Identity(), p1).distances(q);
  const std::vector<double> d2 = MeshDistance(sphere, Eigen::Isometry3d::Identity(), p2).distances(q);
  ASSERT_EQ(d1.size(), q.size());
  EXPECT_EQ(d1, d2);
  for (std::size_t i = 0; i < sphere.vertices.size(); ++i) EXPECT_NEAR(d1[i], 0.0, 1e-12);
}

TEST(MeshDistance, RejectsBadInput) {
  EXPECT_THROW(MeshDistance(TriangleMesh{}), std::invalid_argument);
  TriangleMesh bad = testing::box_mesh(1, 1, 1);
  bad.faces.emplace_back(0, 1, 8);
  EXPECT_THROW(MeshDistance{bad}, std::invalid_argument);
  MeshDistanceParams p;
  p.leaf_size = 0;
  EXPECT_THROW(MeshDistance(testing::box_mesh(1, 1, 1), Eigen::Isometry3d::Identity(), p), std::invalid_argument);
  p = {};
  p.threads = 0;
  EXPECT_THROW(MeshDistance(testing::box_mesh(1, 1, 1), Eigen::Isometry3d::Identity(), p), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon
