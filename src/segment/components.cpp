// Cavity merging and hole filling (private steps, see grid_labels.hpp).
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "grid_labels.hpp"
#include "workspace.hpp"

namespace objrecon::segment::detail {

void merge_occluded(const OrganizedCloud& c, const std::vector<CellClass>& cls, const Table& table,
                    const GeometricParams& p, GridLabels& labels, Workspace& ws) {
  if (!table.found()) return;
  const PlaneFit& fit = *table.fit;
  const auto nl = static_cast<std::size_t>(labels.count);
  if (nl < 2) return;
  const std::size_t n = c.size();
  const int w = c.width;
  const float jump = p.cloud.depth_jump_at_1m;
  // Perimeter and table contact of each component; only components (almost) off the table can
  // be a container's inside.
  std::vector<std::size_t>&plane_contact = ws.out_cells, &perimeter = ws.links;
  plane_contact.assign(nl, 0);
  perimeter.assign(nl, 0);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = c.index(u, v);
      const int b = labels.id[i];
      if (b < 0) continue;
      const std::size_t nbs[4] = {i + 1, i - 1, i + static_cast<std::size_t>(w), i - static_cast<std::size_t>(w)};
      const bool ok[4] = {u + 1 < w, u > 0, v + 1 < c.height, v > 0};
      for (int q = 0; q < 4; ++q) {
        if (!ok[q] || labels.id[nbs[q]] == b) continue;
        ++perimeter[static_cast<std::size_t>(b)];
        // Resting on the table: a table neighbour at the same depth (not seen behind B).
        if (cls[nbs[q]] == CellClass::Plane && depth_continuous(c.points[i].z(), c.points[nbs[q]].z(), jump)) {
          ++plane_contact[static_cast<std::size_t>(b)];
        }
      }
    }
  }
  auto off_table = [&](std::size_t b) {
    return static_cast<double>(plane_contact[b]) <= p.cavity_max_plane_contact * static_cast<double>(perimeter[b]);
  };
  bool any = false;
  for (std::size_t b = 0; b < nl && !any; ++b) any = perimeter[b] > 0 && off_table(b);
  if (!any) return;
  // Voronoi owner of the unlabelled non-plane cells within 4 steps of a component; src is the
  // owning component cell (for its depth).
  std::vector<int>& owner = ws.owner;
  owner = labels.id;
  std::vector<std::size_t>& src = ws.src;
  src.resize(n);
  std::iota(src.begin(), src.end(), std::size_t{0});
  std::vector<std::size_t>&front = ws.front, &next = ws.next;
  front.clear();
  const std::vector<std::uint8_t>& edges = ws.edge_flags_for(w, c.height);
  auto neighbours = [&](std::size_t i, std::size_t* out) {
    return neighbours4(i, static_cast<std::size_t>(w), edges[i], out);
  };
  std::size_t nb[4];
  for (std::size_t i = 0; i < n; ++i) {  // Component cells with a free neighbour start the fronts.
    if (owner[i] < 0) continue;
    const int k = neighbours(i, nb);
    for (int q = 0; q < k; ++q) {
      if (owner[nb[q]] < 0 && cls[nb[q]] != CellClass::Plane) {
        front.push_back(i);
        break;
      }
    }
  }
  for (int step = 0; step < 4 && !front.empty(); ++step) {
    next.clear();
    for (std::size_t i : front) {
      const int k = neighbours(i, nb);
      for (int q = 0; q < k; ++q) {
        const std::size_t j = nb[q];
        if (owner[j] >= 0 || cls[j] == CellClass::Plane) continue;
        owner[j] = owner[i];
        src[j] = src[i];
        next.push_back(j);
      }
    }
    front.swap(next);
  }
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> contact;  // (count, B behind A)
  for (std::size_t i = 0; i < n; ++i) {
    const int b = owner[i];
    if (b < 0) continue;
    const int k = neighbours(i, nb);
    if (!off_table(static_cast<std::size_t>(b))) continue;
    for (int q = 0; q < k; ++q) {
      const std::size_t j = nb[q];
      const int a = owner[j];
      if (a < 0 || a == b) continue;
      auto& e = contact[(static_cast<std::uint64_t>(b) << 32) | static_cast<std::uint32_t>(a)];
      ++e.first;
      const float zb = c.points[src[i]].z(), za = c.points[src[j]].z();
      if (zb > za && !depth_continuous(za, zb, jump)) ++e.second;
    }
  }
  // Main neighbour per component.
  std::vector<int> main_nb(nl, -1);
  std::vector<std::size_t> main_count(nl, 0), main_behind(nl, 0), total(nl, 0);
  for (const auto& [key, e] : contact) {
    const auto b = static_cast<std::size_t>(key >> 32);
    total[b] += e.first;
    if (e.first > main_count[b] || (e.first == main_count[b] && static_cast<int>(key & 0xffffffffu) < main_nb[b])) {
      main_count[b] = e.first;
      main_behind[b] = e.second;
      main_nb[b] = static_cast<int>(key & 0xffffffffu);
    }
  }
  // Tops (98th percentile of height) and top widths, for the candidates and their neighbours.
  std::vector<char> need(nl, 0);
  for (std::size_t b = 0; b < nl; ++b) {
    if (main_nb[b] < 0 || !off_table(b)) continue;
    need[b] = 1;
    need[static_cast<std::size_t>(main_nb[b])] = 1;
  }
  std::vector<std::vector<float>>& heights = ws.heights;
  if (heights.size() < nl) heights.resize(nl);
  for (auto& x : heights) x.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const int l = labels.id[i];
    if (l >= 0 && need[static_cast<std::size_t>(l)]) heights[static_cast<std::size_t>(l)].push_back(table.height[i]);
  }
  std::vector<float> hmax(nl, 0.0f);
  for (std::size_t l = 0; l < nl; ++l) {
    if (!heights[l].empty()) hmax[l] = quantile(heights[l], 0.98);
  }
  // Width of each component's top (cells within cavity_rim_tol of its top) across the view: the
  // in-plane axis perpendicular to the viewing direction.
  Eigen::Vector3d fwd = Eigen::Vector3d::UnitZ() - fit.plane.n.z() * fit.plane.n;
  const Eigen::Vector3d lateral = fit.plane.n.cross(fwd.normalized());
  std::vector<std::vector<float>>& across = ws.across;
  if (across.size() < nl) across.resize(nl);
  for (auto& x : across) x.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const int l = labels.id[i];
    if (l < 0 || !need[static_cast<std::size_t>(l)]) continue;
    const Eigen::Vector3d x = c.points[i].cast<double>();
    if (table.height[i] >= hmax[static_cast<std::size_t>(l)] - p.cavity_rim_tol) {
      across[static_cast<std::size_t>(l)].push_back(static_cast<float>(x.dot(lateral)));
    }
  }
  std::vector<float> rim_width(nl, 0.0f);
  for (std::size_t l = 0; l < nl; ++l) {
    if (across[l].size() >= 2) rim_width[l] = quantile(across[l], 0.95) - quantile(across[l], 0.05);
  }
  UnionFind uf(nl);
  for (std::size_t b = 0; b < nl; ++b) {
    if (main_nb[b] < 0 || !off_table(b)) continue;
    if (2 * main_count[b] < total[b] || 2 * main_behind[b] < main_count[b]) continue;
    // A container's inside: its far rim is level with the near rim of A.
    const auto a = static_cast<std::size_t>(main_nb[b]);
    if (std::abs(hmax[b] - hmax[a]) > p.cavity_rim_tol) continue;
    if (rim_width[b] < p.cavity_min_rim_ratio * rim_width[a]) continue;
    uf.unite(static_cast<int>(b), main_nb[b]);
  }
  for (int& x : labels.id) {
    if (x >= 0) x = uf.find(x);
  }
  compact(labels, ws.map);
}

void fill_holes(const OrganizedCloud& c, const std::vector<CellClass>& cls, float jump, double support_hole_min_area,
                double cell_angle, GridLabels& labels, Workspace& ws) {
  const int w = c.width, h = c.height;
  struct Box {
    int u0, v0, u1, v1;
    std::size_t cells;
  };
  auto boxes_of = [&] {
    std::vector<Box> boxes(static_cast<std::size_t>(labels.count), Box{w, h, -1, -1, 0});
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const int l = labels.id[c.index(u, v)];
        if (l < 0) continue;
        Box& b = boxes[static_cast<std::size_t>(l)];
        b = {std::min(b.u0, u), std::min(b.v0, v), std::max(b.u1, u), std::max(b.v1, v), b.cells + 1};
      }
    }
    return boxes;
  };
  std::vector<Box> boxes = boxes_of();
  std::vector<int>& order = ws.order;
  order.resize(static_cast<std::size_t>(labels.count));
  std::iota(order.begin(), order.end(), 0);
  // Decreasing size, ties in increasing id (a stable sort of the increasing ids, without its buffer).
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const std::size_t ca = boxes[static_cast<std::size_t>(a)].cells, cb = boxes[static_cast<std::size_t>(b)].cells;
    return ca != cb ? ca > cb : a < b;
  });
  std::vector<std::uint8_t>& reached = ws.reached;
  std::vector<int>& stack = ws.int_stack;
  stack.clear();
  // Marks the cells of box b reachable from its border without crossing component l.
  auto flood = [&](const Box& b, int l) {
    const int bw = b.u1 - b.u0 + 1, bh = b.v1 - b.v0 + 1;
    reached.assign(static_cast<std::size_t>(bw) * bh, 0);
    auto push = [&](int u, int v) {
      if (u < b.u0 || v < b.v0 || u > b.u1 || v > b.v1) return;
      const std::size_t k = static_cast<std::size_t>(v - b.v0) * bw + (u - b.u0);
      const std::size_t i = c.index(u, v);
      if (reached[k] || labels.id[i] == l) return;
      reached[k] = 1;
      stack.push_back(static_cast<int>(k));
    };
    for (int u = b.u0; u <= b.u1; ++u) {
      push(u, b.v0);
      push(u, b.v1);
    }
    for (int v = b.v0; v <= b.v1; ++v) {
      push(b.u0, v);
      push(b.u1, v);
    }
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      const int u = b.u0 + k % bw, v = b.v0 + k / bw;
      push(u + 1, v);
      push(u - 1, v);
      push(u, v + 1);
      push(u, v - 1);
    }
  };
  for (const int l : order) {
    const Box b = boxes[static_cast<std::size_t>(l)];
    if (b.cells == 0) continue;  // Merged into another component already.
    const int bw = b.u1 - b.u0 + 1;
    flood(b, l);
    auto inside = [&](int u, int v) { return !reached[static_cast<std::size_t>(v - b.v0) * bw + (u - b.u0)]; };
    // Components wholly inside l that are nowhere in front of it (print on a box, a patch cut off
    // by a crease) belong to l.
    std::vector<std::size_t>&out_cells = ws.out_cells, &front = ws.front_count, &links = ws.links;
    out_cells.assign(static_cast<std::size_t>(labels.count), 0);
    front.assign(out_cells.size(), 0);
    links.assign(out_cells.size(), 0);
    for (int v = b.v0; v <= b.v1; ++v) {
      for (int u = b.u0; u <= b.u1; ++u) {
        const std::size_t i = c.index(u, v);
        const int m = labels.id[i];
        if (m < 0 || m == l) continue;
        const auto mi = static_cast<std::size_t>(m);
        if (!inside(u, v)) {
          ++out_cells[mi];
          continue;
        }
        const std::size_t nb[4] = {i + 1, i - 1, i + static_cast<std::size_t>(w), i - static_cast<std::size_t>(w)};
        const bool ok[4] = {u + 1 < w, u > 0, v + 1 < h, v > 0};
        for (int k = 0; k < 4; ++k) {
          if (!ok[k] || labels.id[nb[k]] != l) continue;
          ++links[mi];
          const float zb = c.points[i].z(), za = c.points[nb[k]].z();
          if (zb > 0.0f && za > 0.0f && zb < za && !depth_continuous(za, zb, jump)) ++front[mi];
        }
      }
    }
    for (int m = 0; m < labels.count; ++m) {
      const auto mi = static_cast<std::size_t>(m);
      const Box& o = boxes[mi];
      if (m == l || o.cells == 0 || out_cells[mi] != 0 || links[mi] == 0) continue;
      if (o.u0 < b.u0 || o.v0 < b.v0 || o.u1 > b.u1 || o.v1 > b.v1 || 10 * front[mi] > links[mi]) continue;
      for (int v = o.v0; v <= o.v1; ++v) {
        for (int u = o.u0; u <= o.u1; ++u) {
          int& x = labels.id[c.index(u, v)];
          if (x == m) x = l;
        }
      }
      boxes[static_cast<std::size_t>(l)].cells += o.cells;
      boxes[mi].cells = 0;
    }
    // Holes: unlabelled, non-plane cells (also without depth) that l encloses.
    for (int v = b.v0; v <= b.v1; ++v) {
      for (int u = b.u0; u <= b.u1; ++u) {
        const std::size_t i = c.index(u, v);
        if (inside(u, v) && labels.id[i] < 0 && cls[i] != CellClass::Plane) labels.id[i] = l;
      }
    }
    // Enclosed patches of support cells of at least support_hole_min_area (image-plane area at
    // their depth, m^2): a container's floor seen over its rim, not the gap in a handle.
    if (!std::isfinite(support_hole_min_area)) continue;
    std::vector<std::size_t>& patch = ws.out_cells;  // reused: the cells of one patch
    for (int v0 = b.v0; v0 <= b.v1; ++v0) {
      for (int u0 = b.u0; u0 <= b.u1; ++u0) {
        auto open = [&](int u, int v) {
          return u >= b.u0 && v >= b.v0 && u <= b.u1 && v <= b.v1 && inside(u, v) && labels.id[c.index(u, v)] < 0 &&
                 cls[c.index(u, v)] == CellClass::Plane;
        };
        if (!open(u0, v0)) continue;
        patch.clear();
        double area = 0.0;
        auto take = [&](int u, int v) {
          reached[static_cast<std::size_t>(v - b.v0) * bw + (u - b.u0)] = 2;  // visited
          patch.push_back(c.index(u, v));
          stack.push_back(v * w + u);
        };
        take(u0, v0);
        while (!stack.empty()) {
          const int k = stack.back();
          stack.pop_back();
          const int u = k % w, v = k / w;
          const double side = static_cast<double>(c.points[c.index(u, v)].z()) * cell_angle;
          area += side * side;
          const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
          for (int d = 0; d < 4; ++d) {
            if (open(u + du[d], v + dv[d])) take(u + du[d], v + dv[d]);
          }
        }
        if (area < support_hole_min_area) continue;
        for (const std::size_t i : patch) labels.id[i] = l;
      }
    }
  }
  compact(labels, ws.map);
}

void claim_invalid(const OrganizedCloud& c, const std::vector<CellClass>& cls, const std::vector<Eigen::Vector3f>& colour,
                   const GeometricParams& p, GridLabels& labels, Workspace& ws) {
  if (p.invalid_reach == 0) return;
  constexpr int kBackground = -2;
  constexpr int kLevels = 64;
  constexpr float kScale = 0.25f;  // Colour difference units per bucket.
  const std::size_t n = c.size();
  const int w = c.width;
  std::vector<int>& owner = ws.owner;
  owner.assign(n, -1);
  std::vector<int>& depth = ws.depth;  // Steps from the nearest valid cell.
  depth.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (cls[i] != CellClass::Invalid) owner[i] = labels.id[i] >= 0 ? labels.id[i] : kBackground;
  }
  using Item = Workspace::Claim;
  std::vector<std::vector<Item>>& bucket = ws.items;
  bucket.resize(kLevels);
  for (auto& q : bucket) q.clear();
  const std::vector<std::uint8_t>& edges = ws.edge_flags_for(w, c.height);
  auto offer = [&](std::size_t from, int cur) {
    if (depth[from] >= p.invalid_reach) return;
    std::size_t nb[4];
    const int nn = neighbours4(from, static_cast<std::size_t>(w), edges[from], nb);
    for (int k = 0; k < nn; ++k) {
      if (owner[nb[k]] != -1) continue;
      const float d = (colour[nb[k]] - colour[from]).norm() * kScale;
      bucket[static_cast<std::size_t>(std::max(cur, std::min(kLevels - 1, static_cast<int>(d))))].push_back({nb[k], from});
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (owner[i] != -1) offer(i, 0);
  }
  for (int cur = 0; cur < kLevels; ++cur) {
    auto& q = bucket[static_cast<std::size_t>(cur)];
    while (!q.empty()) {
      const Item it = q.back();
      q.pop_back();
      if (owner[it.cell] != -1) continue;
      owner[it.cell] = owner[it.from];
      depth[it.cell] = depth[it.from] + 1;
      offer(it.cell, cur);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (cls[i] == CellClass::Invalid && owner[i] >= 0) labels.id[i] = owner[i];
  }
}

}  // namespace objrecon::segment::detail
