#include "objrecon/core/mesh_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

namespace objrecon {

namespace {

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  if (l2 == 0) return a;
  const double t = std::clamp((p - a).dot(ab) / l2, 0.0, 1.0);
  return a + t * ab;
}

Eigen::Vector3d closest_on_edges(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c) {
  const Eigen::Vector3d x[3] = {closest_on_segment(p, a, b), closest_on_segment(p, b, c),
                                closest_on_segment(p, c, a)};
  int best = 0;
  for (int i = 1; i < 3; ++i) {
    if ((x[i] - p).squaredNorm() < (x[best] - p).squaredNorm()) best = i;
  }
  return x[best];
}

}  // namespace

// Voronoi-region classification of p against the vertices, edges and face of the triangle.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a;
  if (ab.cross(ac).squaredNorm() <= 1e-30 * ab.squaredNorm() * ac.squaredNorm()) {
    return closest_on_edges(p, a, b, c);  // degenerate (collinear or repeated corners)
  }
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) return closest_on_edges(p, a, b, c);
  return a + (vb / sum) * ab + (vc / sum) * ac;
}

void MeshDistanceParams::validate() const {
  if (leaf_size < 1) throw std::invalid_argument("MeshDistanceParams: leaf_size must be >= 1, got " +
                                                 std::to_string(leaf_size));
  if (threads < 1) throw std::invalid_argument("MeshDistanceParams: threads must be >= 1, got " +
                                               std::to_string(threads));
}

MeshDistance::MeshDistance(const TriangleMesh& mesh, const Eigen::Isometry3d& T, const MeshDistanceParams& params)
    : params_(params) {
  params_.validate();
  if (mesh.faces.empty()) throw std::invalid_argument("MeshDistance: the mesh has no faces");
  const int nv = static_cast<int>(mesh.vertices.size());
  std::vector<Eigen::Vector3d> v(mesh.vertices.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = T * mesh.vertices[i].cast<double>();
  tri_.reserve(mesh.faces.size());
  std::vector<Eigen::Vector3d> centroids;
  centroids.reserve(mesh.faces.size());
  for (std::size_t fi = 0; fi < mesh.faces.size(); ++fi) {
    const auto& f = mesh.faces[fi];
    if (f.minCoeff() < 0 || f.maxCoeff() >= nv) {
      throw std::invalid_argument("MeshDistance: face " + std::to_string(fi) + " has a vertex index out of range (" +
                                  std::to_string(nv) + " vertices)");
    }
    tri_.push_back({v[f[0]], v[f[1]], v[f[2]], static_cast<std::int32_t>(fi)});
    centroids.push_back((v[f[0]] + v[f[1]] + v[f[2]]) / 3.0);
  }
  nodes_.reserve(2 * tri_.size() / params_.leaf_size + 1);
  build(0, static_cast<std::int32_t>(tri_.size()), centroids);
}

// Median split of the centroids along the longest axis of their bounds.
std::int32_t MeshDistance::build(std::int32_t begin, std::int32_t end, std::vector<Eigen::Vector3d>& centroids) {
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, cbox;
  for (std::int32_t i = begin; i < end; ++i) {
    box.extend(tri_[i].a).extend(tri_[i].b).extend(tri_[i].c);
    cbox.extend(centroids[i]);
  }
  nodes_[id].box = box;
  if (end - begin <= params_.leaf_size) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  cbox.sizes().maxCoeff(&axis);
  const std::int32_t mid = begin + (end - begin) / 2;
  // Sort an index permutation, then apply it to triangles and centroids together.
  std::vector<std::int32_t> order(end - begin);
  for (std::int32_t i = 0; i < end - begin; ++i) order[i] = begin + i;
  std::nth_element(order.begin(), order.begin() + (mid - begin), order.end(),
                   [&](std::int32_t x, std::int32_t y) { return centroids[x][axis] < centroids[y][axis]; });
  std::vector<Tri> t(order.size());
  std::vector<Eigen::Vector3d> c(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    t[i] = tri_[order[i]];
    c[i] = centroids[order[i]];
  }
  std::copy(t.begin(), t.end(), tri_.begin() + begin);
  std::copy(c.begin(), c.end(), centroids.begin() + begin);
  const std::int32_t l = build(begin, mid, centroids);
  const std::int32_t r = build(mid, end, centroids);
  nodes_[id].left = l;
  nodes_[id].right = r;
  return id;
}

ClosestPoint MeshDistance::closest(const Eigen::Vector3d& q) const {
  double best2 = std::numeric_limits<double>::infinity();
  ClosestPoint out;
  // Depth-first, nearer child first; a subtree is skipped when its box is no closer than best.
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (n.box.squaredExteriorDistance(q) >= best2) continue;
    if (n.left < 0) {
      for (std::int32_t i = n.begin; i < n.end; ++i) {
        const Tri& t = tri_[i];
        const Eigen::Vector3d x = closest_point_on_triangle(q, t.a, t.b, t.c);
        const double d2 = (x - q).squaredNorm();
        if (d2 < best2) {
          best2 = d2;
          out.point = x;
          out.face = t.face;
        }
      }
      continue;
    }
    const double dl = nodes_[n.left].box.squaredExteriorDistance(q);
    const double dr = nodes_[n.right].box.squaredExteriorDistance(q);
    if (dl <= dr) {
      stack[top++] = n.right;
      stack[top++] = n.left;
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  out.distance = std::sqrt(best2);
  return out;
}

std::vector<double> MeshDistance::distances(const std::vector<Eigen::Vector3d>& queries) const {
  std::vector<double> out(queries.size());
  const std::size_t nt = std::min<std::size_t>(static_cast<std::size_t>(params_.threads),
                                               std::max<std::size_t>(1, queries.size() / 256));
  auto work = [&](std::size_t k) {
    for (std::size_t i = k; i < queries.size(); i += nt) out[i] = distance(queries[i]);
  };
  if (nt <= 1) {
    work(0);
    return out;
  }
  std::vector<std::thread> pool;
  for (std::size_t k = 0; k < nt; ++k) pool.emplace_back(work, k);
  for (auto& th : pool) th.join();
  return out;
}

}  // namespace objrecon
