// Full-resolution masks of the geometric segmenter (private step, see grid_labels.hpp).
#include <algorithm>
#include <cmath>

#include "grid_labels.hpp"
#include "objrecon/core/camera.hpp"
#include "parallel.hpp"

namespace objrecon::segment::detail {

namespace {

// Label of a full-resolution pixel on a component border: the 3x3 neighbourhood cell of
// closest inverse depth that is continuous with the pixel, unless the pixel lies on the plane.
int border_label(const Frame& f, const OrganizedCloud& c, const Table& table, const GeometricParams& p,
                 const GridLabels& g, int u, int v, int cu, int cv) {
  const float z = f.depth.at(u, v);
  if (!(z > 0.0f)) return g.id[c.index(cu, cv)];  // No depth: the cell's label.
  const float jump = p.cloud.depth_jump_at_1m;
  int best = -1;
  float best_d = 1e30f;
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const int uu = cu + du, vv = cv + dv;
      if (uu < 0 || vv < 0 || uu >= c.width || vv >= c.height) continue;
      const std::size_t j = c.index(uu, vv);
      if (g.id[j] < 0 || !c.valid(j)) continue;
      const float zj = c.points[j].z();
      const float d = std::abs(1.0f / zj - 1.0f / z);
      if (d < best_d && depth_continuous(z, zj, jump)) {
        best_d = d;
        best = g.id[j];
      }
    }
  }
  if (best >= 0 && table.found()) {
    const Eigen::Vector3d x = backproject(f.intrinsics, u, v, z);
    if (table.on_table(c.index(cu, cv), table.fit->plane.distance(x), z, p)) return -1;
  }
  return best;
}

}  // namespace

std::vector<Instance> full_resolution_instances(const Frame& f, const OrganizedCloud& c, const Table& table,
                                                const GeometricParams& p, const GridLabels& g) {
  const int W = f.depth.width, H = f.depth.height, s = c.step;
  // Cells whose 3x3 neighbourhood holds one label are interior; the others need per-pixel work.
  std::vector<std::uint8_t> uniform(c.size(), 1);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const int l = g.id[c.index(u, v)];
      for (int dv = -1; dv <= 1 && uniform[c.index(u, v)]; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int uu = std::clamp(u + du, 0, c.width - 1), vv = std::clamp(v + dv, 0, c.height - 1);
          if (g.id[c.index(uu, vv)] != l) {
            uniform[c.index(u, v)] = 0;
            break;
          }
        }
      }
    }
  }
  Image<int> full(W, H, -1);
  parallel_rows(H, p.threads, [&](int b, int e) {
    for (int v = b; v < e; ++v) {
      const int cv = v / s;
      for (int u = 0; u < W; ++u) {
        const int cu = u / s;
        const std::size_t ci = c.index(cu, cv);
        full.at(u, v) = uniform[ci] ? g.id[ci] : border_label(f, c, table, p, g, u, v, cu, cv);
      }
    }
  });
  const auto nl = static_cast<std::size_t>(g.count);
  std::vector<Instance> out(nl);
  std::vector<std::size_t> area(nl, 0), valid(nl, 0);
  for (auto& inst : out) {
    inst.mask = MaskImage(W, H, 0);
    inst.class_id = 0;
    inst.class_name = "object";
    inst.box = BBox{W, H, 0, 0};
  }
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const int l = full.at(u, v);
      if (l < 0) continue;
      const auto li = static_cast<std::size_t>(l);
      Instance& inst = out[li];
      inst.mask.at(u, v) = 1;
      ++area[li];
      valid[li] += f.depth.at(u, v) > 0.0f;
      BBox& bb = inst.box;
      bb = {std::min(bb.u0, u), std::min(bb.v0, v), std::max(bb.u1, u + 1), std::max(bb.v1, v + 1)};
    }
  }
  std::vector<Instance> kept;
  const double ref = 4.0 * static_cast<double>(p.min_pixels);
  for (std::size_t l = 0; l < nl; ++l) {
    if (area[l] < p.min_pixels) continue;
    const double a = static_cast<double>(area[l]);
    out[l].score = static_cast<float>(static_cast<double>(valid[l]) / a * std::min(1.0, a / ref));
    kept.push_back(std::move(out[l]));
  }
  std::stable_sort(kept.begin(), kept.end(), [](const Instance& a, const Instance& b) { return a.score > b.score; });
  return kept;
}

}  // namespace objrecon::segment::detail
