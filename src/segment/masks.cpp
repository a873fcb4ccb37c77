// Full-resolution masks of the geometric segmenter (private step, see grid_labels.hpp).
#include <algorithm>
#include <cmath>

#include "grid_labels.hpp"
#include "objrecon/core/camera.hpp"
#include "parallel.hpp"
#include "workspace.hpp"

namespace objrecon::segment::detail {

namespace {

// Label of a full-resolution pixel on a component border: the 3x3 neighbourhood cell of
// closest depth that is continuous with the pixel, unless the pixel lies on the table. A pixel
// without depth keeps its cell's label.
int border_label(const Frame& f, const OrganizedCloud& c, const Table& table, const GeometricParams& p,
                 const GridLabels& g, int u, int v, int cu, int cv) {
  const float z = f.depth.data[static_cast<std::size_t>(v) * f.depth.width + u];
  if (!(z > 0.0f)) return g.id[c.index(cu, cv)];
  const float jz = p.cloud.depth_jump_at_1m * z;
  int best = -1;
  float best_d = 1e30f;
  for (int vv = std::max(0, cv - 1); vv <= std::min(c.height - 1, cv + 1); ++vv) {
    for (int uu = std::max(0, cu - 1); uu <= std::min(c.width - 1, cu + 1); ++uu) {
      const std::size_t j = c.index(uu, vv);
      if (g.id[j] < 0) continue;
      const float zj = c.points[j].z();
      const float d = std::abs(zj - z);
      if (zj > 0.0f && d < best_d && d <= jz * zj) {  // depth_continuous(z, zj)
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

void full_resolution_instances(const Frame& f, const OrganizedCloud& c, const Table& table, const GeometricParams& p,
                               const GridLabels& g, Workspace& ws, std::vector<Instance>& kept) {
  const int W = f.depth.width, H = f.depth.height, s = c.step, cw = c.width, ch = c.height;
  // The masks of the previous results and candidates are reused.
  for (Instance& x : kept) {
    if (!x.mask.data.empty()) ws.spare.push_back(std::move(x.mask));
  }
  kept.clear();
  // Cells whose 3x3 neighbourhood holds one label are interior; the others need per-pixel work.
  std::vector<std::uint8_t>&hsame = ws.hsame, &uniform = ws.uniform;
  hsame.resize(c.size());
  uniform.resize(c.size());
  for (int v = 0; v < ch; ++v) {
    for (int u = 0; u < cw; ++u) {
      const std::size_t i = c.index(u, v);
      hsame[i] = g.id[c.index(std::max(0, u - 1), v)] == g.id[i] && g.id[c.index(std::min(cw - 1, u + 1), v)] == g.id[i];
    }
  }
  for (int v = 0; v < ch; ++v) {
    const std::size_t up = c.index(0, std::max(0, v - 1)), dn = c.index(0, std::min(ch - 1, v + 1));
    for (int u = 0; u < cw; ++u) {
      const std::size_t i = c.index(u, v), a = up + u, b = dn + u;
      uniform[i] = hsame[i] && hsame[a] && hsame[b] && g.id[a] == g.id[i] && g.id[b] == g.id[i];
    }
  }
  // Candidate instances: components whose cells could cover min_pixels (a border can add at
  // most one ring of cells). Their grid boxes, grown by one cell, bound their pixels.
  const auto nl = static_cast<std::size_t>(g.count);
  std::vector<BBox>& cell_box = ws.cell_box;
  cell_box.assign(nl, BBox{cw, ch, 0, 0});
  std::vector<std::size_t>& cells = ws.votes;
  cells.assign(nl, 0);
  std::vector<double>&zsum = ws.zsum, &nz = ws.nz;  // Depths of the valid cells, for min_pixels_at.
  zsum.assign(nl, 0.0);
  nz.assign(nl, 0.0);
  for (int v = 0; v < ch; ++v) {
    for (int u = 0; u < cw; ++u) {
      const int l = g.id[c.index(u, v)];
      if (l < 0) continue;
      if (c.valid(c.index(u, v))) {
        zsum[static_cast<std::size_t>(l)] += c.points[c.index(u, v)].z();
        nz[static_cast<std::size_t>(l)] += 1.0;
      }
      BBox& bb = cell_box[static_cast<std::size_t>(l)];
      bb = {std::min(bb.u0, u), std::min(bb.v0, v), std::max(bb.u1, u + 1), std::max(bb.v1, v + 1)};
      ++cells[static_cast<std::size_t>(l)];
    }
  }
  std::vector<int>& slot = ws.size;
  slot.assign(nl, -1);
  std::vector<double>& min_px = ws.min_px;
  min_px.assign(nl, 0.0);
  std::vector<Instance>& cand = ws.cand;
  for (Instance& x : cand) {
    if (!x.mask.data.empty()) ws.spare.push_back(std::move(x.mask));
  }
  std::size_t ncand = 0;
  const std::size_t cell_px = static_cast<std::size_t>(s) * static_cast<std::size_t>(s);
  for (std::size_t l = 0; l < nl; ++l) {
    const BBox& cb = cell_box[l];
    const auto ring = static_cast<std::size_t>(2 * (cb.width() + cb.height()) + 4);
    min_px[l] = p.min_pixels_at(nz[l] > 0.0 ? zsum[l] / nz[l] : 0.0);
    if (static_cast<double>((cells[l] + ring) * cell_px) < min_px[l]) continue;
    slot[l] = static_cast<int>(ncand);
    if (cand.size() <= ncand) cand.resize(ncand + 1);
    Instance& x = cand[ncand++];
    x = Instance{};
    if (!ws.spare.empty()) {
      x.mask = std::move(ws.spare.back());
      ws.spare.pop_back();
    }
    x.mask.width = W;
    x.mask.height = H;
    x.mask.data.assign(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), 0);
  }
  // Per-pixel labels, one cell block at a time, written into the candidates' masks.
  parallel_rows(ch, p.threads, [&](int b, int e) {
    for (int cv = b; cv < e; ++cv) {
      const int v0 = cv * s, v1 = std::min(H, v0 + s);
      for (int cu = 0; cu < cw; ++cu) {
        const std::size_t ci = c.index(cu, cv);
        if (uniform[ci] && g.id[ci] < 0) continue;
        const int u0 = cu * s, u1 = std::min(W, u0 + s);
        for (int v = v0; v < v1; ++v) {
          for (int u = u0; u < u1; ++u) {
            const int l = uniform[ci] ? g.id[ci] : border_label(f, c, table, p, g, u, v, cu, cv);
            if (l < 0 || slot[static_cast<std::size_t>(l)] < 0) continue;
            cand[static_cast<std::size_t>(slot[static_cast<std::size_t>(l)])].mask.data[static_cast<std::size_t>(v) * W + u] = 1;
          }
        }
      }
    }
  });
  const double ref = 4.0 * static_cast<double>(p.min_pixels);
  for (std::size_t l = 0; l < nl; ++l) {
    if (slot[l] < 0) continue;
    Instance& inst = cand[static_cast<std::size_t>(slot[l])];
    const BBox& cb = cell_box[l];
    const int bu0 = std::max(0, (cb.u0 - 1) * s), bv0 = std::max(0, (cb.v0 - 1) * s);
    const int bu1 = std::min(W, (cb.u1 + 1) * s), bv1 = std::min(H, (cb.v1 + 1) * s);
    std::size_t area = 0, valid = 0;
    BBox bb{W, H, 0, 0};
    for (int v = bv0; v < bv1; ++v) {
      const std::uint8_t* m = &inst.mask.data[static_cast<std::size_t>(v) * W];
      const float* d = &f.depth.data[static_cast<std::size_t>(v) * W];
      for (int u = bu0; u < bu1; ++u) {
        if (!m[u]) continue;
        ++area;
        valid += d[u] > 0.0f;
        bb = {std::min(bb.u0, u), std::min(bb.v0, v), std::max(bb.u1, u + 1), std::max(bb.v1, v + 1)};
      }
    }
    if (static_cast<double>(area) < min_px[l]) continue;
    inst.class_id = 0;
    inst.class_name = "object";
    inst.box = bb;
    const double a = static_cast<double>(area);
    inst.score = static_cast<float>(static_cast<double>(valid) / a * std::min(1.0, a / ref));
    kept.push_back(std::move(inst));
  }
  // Stable insertion sort by decreasing score (few instances; std::stable_sort would allocate).
  for (std::size_t i = 1; i < kept.size(); ++i) {
    for (std::size_t j = i; j > 0 && kept[j].score > kept[j - 1].score; --j) std::swap(kept[j], kept[j - 1]);
  }
}

}  // namespace objrecon::segment::detail
