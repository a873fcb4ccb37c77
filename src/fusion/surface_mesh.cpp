#include "objrecon/fusion/surface_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

namespace objrecon::fusion {
namespace {

// Corner c of a cube is at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
// Kuhn subdivision: one tetrahedron per axis order; corners 0 -> +e_a -> +e_b -> 7.
constexpr std::array<std::array<int, 3>, 6> kAxisOrders{
    {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};

struct Builder {
  const SdfGrid& g;
  SurfaceMesh mesh;
  std::unordered_map<std::uint64_t, int> edge_vertex;  ///< (lower corner voxel, offset code) -> vertex

  /// Vertex on the lattice edge from voxel a to voxel b = a + offset (offset in {0,1}^3).
  int vertex(const Eigen::Vector3i& a, int code) {
    const Eigen::Vector3i b = a + Eigen::Vector3i(code & 1, (code >> 1) & 1, (code >> 2) & 1);
    const std::uint64_t key = static_cast<std::uint64_t>(g.index(a.x(), a.y(), a.z())) * 8u + static_cast<std::uint64_t>(code);
    const auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const std::size_t ia = g.index(a.x(), a.y(), a.z()), ib = g.index(b.x(), b.y(), b.z());
    const float da = g.sdf[ia], db = g.sdf[ib];
    const float t = std::clamp(da / (da - db), 0.0f, 1.0f);
    const Eigen::Vector3f p = g.center(a.x(), a.y(), a.z()).cast<float>() * (1 - t) +
                              g.center(b.x(), b.y(), b.z()).cast<float>() * t;
    Rgb8 c;
    if (!g.color.empty()) {
      const Rgb8 ca = g.color[ia], cb = g.color[ib];
      auto mix = [t](std::uint8_t x, std::uint8_t y) {
        return static_cast<std::uint8_t>(std::lround(x * (1 - t) + y * t));
      };
      c = {mix(ca.r, cb.r), mix(ca.g, cb.g), mix(ca.b, cb.b)};
    }
    const int id = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(p);
    mesh.normals.push_back(Eigen::Vector3f::Zero());
    mesh.colors.push_back(c);
    edge_vertex.emplace(key, id);
    return id;
  }

  /// Adds triangle (a, b, c) whose corners lie on the lattice edges with midpoints (ma, mb, mc),
  /// flipped if needed so that it faces along `out`. The orientation is decided on the
  /// midpoints, which never form a degenerate triangle, so it is the same in every cube.
  void triangle(int a, int b, int c, const Eigen::Vector3f& ma, const Eigen::Vector3f& mb, const Eigen::Vector3f& mc,
                const Eigen::Vector3f& out) {
    if ((mb - ma).cross(mc - ma).dot(out) < 0) std::swap(b, c);
    mesh.faces.emplace_back(a, b, c);
  }

  void tetrahedron(const std::array<Eigen::Vector3i, 4>& v, const std::array<float, 4>& d) {
    int inside[4], outside[4], ni = 0, no = 0;
    for (int q = 0; q < 4; ++q) (d[q] < 0 ? inside[ni++] : outside[no++]) = q;
    if (ni == 0 || no == 0) return;
    Eigen::Vector3f cin = Eigen::Vector3f::Zero(), cout = Eigen::Vector3f::Zero();
    for (int q = 0; q < ni; ++q) cin += v[inside[q]].cast<float>();
    for (int q = 0; q < no; ++q) cout += v[outside[q]].cast<float>();
    const Eigen::Vector3f out = cout / static_cast<float>(no) - cin / static_cast<float>(ni);
    // Tetrahedron corners are ordered componentwise (Kuhn), so every edge goes from a lower
    // corner to a higher one by an offset in {0,1}^3.
    auto mid = [&](int p, int q) { return 0.5f * (v[p] + v[q]).cast<float>(); };
    auto edge = [&](int p, int q) {
      const Eigen::Vector3i& lo = (v[p].array() <= v[q].array()).all() ? v[p] : v[q];
      const Eigen::Vector3i& hi = (&lo == &v[p]) ? v[q] : v[p];
      const Eigen::Vector3i o = hi - lo;
      return vertex(lo, o.x() | (o.y() << 1) | (o.z() << 2));
    };
    if (ni == 1 || no == 1) {
      const bool one_in = ni == 1;
      const int s = one_in ? inside[0] : outside[0];
      const int* others = one_in ? outside : inside;
      triangle(edge(s, others[0]), edge(s, others[1]), edge(s, others[2]), mid(s, others[0]), mid(s, others[1]),
               mid(s, others[2]), out);
    } else {
      const int a = edge(inside[0], outside[0]), b = edge(inside[0], outside[1]);
      const int c = edge(inside[1], outside[1]), e = edge(inside[1], outside[0]);
      const Eigen::Vector3f ma = mid(inside[0], outside[0]), mb = mid(inside[0], outside[1]);
      const Eigen::Vector3f mc = mid(inside[1], outside[1]), me = mid(inside[1], outside[0]);
      triangle(a, b, c, ma, mb, mc, out);
      triangle(a, c, e, ma, mc, me, out);
    }
  }
};

}  // namespace

void MeshParams::validate() const {
  if (!(min_weight > 0)) throw std::invalid_argument("MeshParams: min_weight must be > 0");
  if (!(max_jump_voxels > 0)) throw std::invalid_argument("MeshParams: max_jump_voxels must be > 0");
}

SurfaceMesh extract_mesh(const SdfGrid& g, const MeshParams& params) {
  params.validate();
  if (g.sdf.size() != g.size() || g.weight.size() != g.size())
    throw std::invalid_argument("extract_mesh: grid arrays do not match its size");
  Builder b{g, {}, {}};
  const float jump = params.max_jump_voxels * static_cast<float>(g.voxel_size);
  for (int k = 0; k + 1 < g.nz; ++k)
    for (int j = 0; j + 1 < g.ny; ++j)
      for (int i = 0; i + 1 < g.nx; ++i) {
        std::array<float, 8> d{};
        bool ok = true, neg = false, pos = false;
        float lo = 1e30f, hi = -1e30f;
        for (int c = 0; c < 8 && ok; ++c) {
          const std::size_t idx = g.index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          ok = g.weight[idx] >= params.min_weight;
          d[c] = g.sdf[idx];
          (d[c] < 0 ? neg : pos) = true;
          lo = std::min(lo, d[c]);
          hi = std::max(hi, d[c]);
        }
        if (!ok || !neg || !pos || hi - lo > jump) continue;
        const Eigen::Vector3i base(i, j, k);
        for (const auto& order : kAxisOrders) {
          std::array<Eigen::Vector3i, 4> v;
          std::array<float, 4> dv{};
          int c = 0;
          v[0] = base;
          dv[0] = d[0];
          for (int s = 0; s < 3; ++s) {
            c |= 1 << order[s];
            v[s + 1] = base + Eigen::Vector3i(c & 1, (c >> 1) & 1, (c >> 2) & 1);
            dv[s + 1] = d[c];
          }
          b.tetrahedron(v, dv);
        }
      }
  // Vertex normals: area-weighted face normals (faces point outwards).
  for (const auto& f : b.mesh.faces) {
    const Eigen::Vector3f n = (b.mesh.vertices[f[1]] - b.mesh.vertices[f[0]]).cross(b.mesh.vertices[f[2]] - b.mesh.vertices[f[0]]);
    for (int q = 0; q < 3; ++q) b.mesh.normals[f[q]] += n;
  }
  for (auto& n : b.mesh.normals)
    if (n.norm() > 0) n.normalize();
  return std::move(b.mesh);
}

}  // namespace objrecon::fusion
