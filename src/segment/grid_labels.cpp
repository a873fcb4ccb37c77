#include "grid_labels.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace objrecon::segment::detail {

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Renumbers ids (skipping -1) to 0..n-1 in order of first appearance.
void compact(GridLabels& g) {
  std::vector<int> map(static_cast<std::size_t>(std::max(g.count, 0)), -1);
  int next = 0;
  for (int& x : g.id) {
    if (x < 0) continue;
    int& m = map[static_cast<std::size_t>(x)];
    if (m < 0) m = next++;
    x = m;
  }
  g.count = next;
}

// Fraction-th order statistic of v (v is reordered).
float quantile(std::vector<float>& v, double fraction) {
  const auto k = static_cast<std::size_t>(fraction * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Border evidence between neighbouring cells: their boundary strengths, and the inverse-depth
// step relative to the depth-jump threshold (2 at the threshold: a depth jump).
float link_strength(const OrganizedCloud& c, const std::vector<float>& strength, std::size_t a, std::size_t b,
                    float jump) {
  const float step = std::abs(1.0f / c.points[a].z() - 1.0f / c.points[b].z()) * (2.0f / jump);
  return std::max({strength[a], strength[b], step});
}

}  // namespace

GridLabels watershed_regions(const OrganizedCloud& c, const std::vector<CellClass>& cls,
                             const std::vector<float>& strength, const GeometricParams& p) {
  const std::size_t n = c.size();
  const float jump = p.cloud.depth_jump_at_1m;
  const auto seed_level = static_cast<float>(p.seed_level);
  const int w = c.width;
  auto linked = [&](std::size_t a, std::size_t b) {
    return cls[b] == CellClass::Object && depth_continuous(c.points[a].z(), c.points[b].z(), jump);
  };
  // Seeds: cells of low strength joined by links of low strength.
  UnionFind uf(n);
  auto is_seed = [&](std::size_t i) { return cls[i] == CellClass::Object && strength[i] < seed_level; };
  auto seed_link = [&](std::size_t a, std::size_t b) {
    return is_seed(b) && link_strength(c, strength, a, b, jump) < seed_level;
  };
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = c.index(u, v);
      if (!is_seed(i)) continue;
      if (u + 1 < w && seed_link(i, i + 1)) uf.unite(static_cast<int>(i), static_cast<int>(i + 1));
      const std::size_t d = i + static_cast<std::size_t>(w);
      if (v + 1 < c.height && seed_link(i, d)) uf.unite(static_cast<int>(i), static_cast<int>(d));
    }
  }
  std::vector<int> size(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (is_seed(i)) ++size[static_cast<std::size_t>(uf.find(static_cast<int>(i)))];
  }
  GridLabels g;
  g.id.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_seed(i)) continue;
    const int root = uf.find(static_cast<int>(i));
    if (size[static_cast<std::size_t>(root)] >= p.min_seed_cells) g.id[i] = root;
  }
  // Flood in increasing strength with a bucket queue; priorities never drop below the level
  // being processed, so the queue pointer only moves forward.
  constexpr int kLevels = 64;
  constexpr float kMax = 2.0f;
  auto level = [&](std::size_t i, std::size_t j) {
    const float x = link_strength(c, strength, i, j, jump);
    return std::min(kLevels - 1, static_cast<int>(x * (static_cast<float>(kLevels) / kMax)));
  };
  std::vector<std::vector<std::size_t>> bucket(kLevels);
  std::vector<int> from(n, -1);  // Label offered to a queued cell.
  auto offer = [&](std::size_t i, int cur) {
    const int u = static_cast<int>(i % static_cast<std::size_t>(w)), v = static_cast<int>(i / static_cast<std::size_t>(w));
    const std::size_t nb[4] = {i + 1, i - 1, i + static_cast<std::size_t>(w), i - static_cast<std::size_t>(w)};
    const bool ok[4] = {u + 1 < w, u > 0, v + 1 < c.height, v > 0};
    for (int k = 0; k < 4; ++k) {
      const std::size_t j = nb[k];
      if (!ok[k] || g.id[j] >= 0 || from[j] >= 0 || !linked(i, j)) continue;
      from[j] = g.id[i];
      bucket[static_cast<std::size_t>(std::max(cur, level(i, j)))].push_back(j);
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (g.id[i] >= 0) offer(i, 0);
  }
  for (int cur = 0; cur < kLevels; ++cur) {
    auto& q = bucket[static_cast<std::size_t>(cur)];
    while (!q.empty()) {
      const std::size_t i = q.back();
      q.pop_back();
      if (g.id[i] >= 0) continue;
      g.id[i] = from[i];
      offer(i, cur);
    }
  }
  // Object cells no seed reached: regions of their own.
  UnionFind rest(n);
  auto orphan = [&](std::size_t i) { return cls[i] == CellClass::Object && g.id[i] < 0; };
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = c.index(u, v);
      if (!orphan(i)) continue;
      if (u + 1 < w && orphan(i + 1) && linked(i, i + 1)) rest.unite(static_cast<int>(i), static_cast<int>(i + 1));
      const std::size_t d = i + static_cast<std::size_t>(w);
      if (v + 1 < c.height && orphan(d) && linked(i, d)) rest.unite(static_cast<int>(i), static_cast<int>(d));
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (orphan(i)) g.id[i] = rest.find(static_cast<int>(i));
  }
  g.count = static_cast<int>(n);
  compact(g);
  return g;
}

void merge_regions(const OrganizedCloud& c, const std::vector<CellClass>& cls, const std::vector<float>& strength,
                   const GeometricParams& p, GridLabels& labels) {
  (void)cls;
  const float jump = p.cloud.depth_jump_at_1m;
  struct Border {
    double sum = 0.0;
    int count = 0;
  };
  std::unordered_map<std::uint64_t, Border> borders;
  auto visit = [&](std::size_t a, std::size_t b) {
    const int la = labels.id[a], lb = labels.id[b];
    if (la < 0 || lb < 0 || la == lb) return;
    const auto key = (static_cast<std::uint64_t>(std::min(la, lb)) << 32) | static_cast<std::uint32_t>(std::max(la, lb));
    Border& e = borders[key];
    e.sum += std::min(2.0f, link_strength(c, strength, a, b, jump));
    ++e.count;
  };
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const std::size_t i = c.index(u, v);
      if (u + 1 < c.width) visit(i, i + 1);
      if (v + 1 < c.height) visit(i, i + static_cast<std::size_t>(c.width));
    }
  }
  UnionFind uf(static_cast<std::size_t>(labels.count));
  for (const auto& [key, e] : borders) {
    if (e.sum < p.merge_level * e.count) {
      uf.unite(static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu));
    }
  }
  for (int& x : labels.id) {
    if (x >= 0) x = uf.find(x);
  }
  compact(labels);
}

void filter_components(const OrganizedCloud& c, const PlaneFit& fit, const GeometricParams& p, GridLabels& labels) {
  const auto nl = static_cast<std::size_t>(labels.count);
  std::vector<std::vector<float>> heights(nl);
  std::vector<std::size_t> inside(nl, 0), count(nl, 0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int l = labels.id[i];
    if (l < 0) continue;
    const auto li = static_cast<std::size_t>(l);
    ++count[li];
    if (!fit.found) continue;
    const Eigen::Vector3d x = c.points[i].cast<double>();
    heights[li].push_back(static_cast<float>(fit.plane.distance(x)));
    inside[li] += fit.hull_depth(fit.to_plane(x)) > -p.hull_margin;
  }
  const double cell_px = static_cast<double>(c.step) * c.step;
  std::vector<char> keep(nl, 0);
  for (std::size_t l = 0; l < nl; ++l) {
    if (static_cast<double>(count[l]) * cell_px < static_cast<double>(p.min_pixels)) continue;
    if (fit.found) {
      if (static_cast<double>(inside[l]) < p.min_inside_fraction * static_cast<double>(count[l])) continue;
      if (quantile(heights[l], 0.02) > p.max_base_height) continue;
      if (quantile(heights[l], 0.98) > p.max_height) continue;
    }
    keep[l] = 1;
  }
  for (int& x : labels.id) {
    if (x >= 0 && !keep[static_cast<std::size_t>(x)]) x = -1;
  }
  compact(labels);
}

void merge_occluded(const OrganizedCloud& c, const std::vector<CellClass>& cls, const PlaneFit& fit,
                    const GeometricParams& p, GridLabels& labels) {
  const auto nl = static_cast<std::size_t>(labels.count);
  if (nl < 2) return;
  const std::size_t n = c.size();
  const int w = c.width;
  // Voronoi owner of the unlabelled non-plane cells within 4 steps of a component; src is the
  // owning component cell (for its depth).
  std::vector<int> owner = labels.id;
  std::vector<std::size_t> src(n);
  std::iota(src.begin(), src.end(), std::size_t{0});
  std::vector<std::size_t> front, next;
  for (std::size_t i = 0; i < n; ++i) {
    if (owner[i] >= 0) front.push_back(i);
  }
  auto neighbours = [&](std::size_t i, std::size_t* out) {
    const int u = static_cast<int>(i % static_cast<std::size_t>(w)), v = static_cast<int>(i / static_cast<std::size_t>(w));
    int k = 0;
    if (u + 1 < w) out[k++] = i + 1;
    if (u > 0) out[k++] = i - 1;
    if (v + 1 < c.height) out[k++] = i + static_cast<std::size_t>(w);
    if (v > 0) out[k++] = i - static_cast<std::size_t>(w);
    return k;
  };
  std::size_t nb[4];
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
  std::vector<std::size_t> plane_contact(nl, 0), perimeter(nl, 0);
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> contact;  // (count, B behind A)
  const float jump = p.cloud.depth_jump_at_1m;
  for (std::size_t i = 0; i < n; ++i) {
    const int b = owner[i];
    if (b < 0) continue;
    const int k = neighbours(i, nb);
    for (int q = 0; q < k; ++q) {
      const std::size_t j = nb[q];
      if (labels.id[i] == b && labels.id[j] != b) {
        ++perimeter[static_cast<std::size_t>(b)];
        if (cls[j] == CellClass::Plane) ++plane_contact[static_cast<std::size_t>(b)];
      }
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
  std::vector<std::vector<float>> heights(nl);
  for (std::size_t i = 0; i < n; ++i) {
    if (labels.id[i] >= 0) heights[static_cast<std::size_t>(labels.id[i])].push_back(static_cast<float>(fit.plane.distance(c.points[i].cast<double>())));
  }
  std::vector<float> hmax(nl);
  for (std::size_t l = 0; l < nl; ++l) hmax[l] = quantile(heights[l], 0.98);
  // Width of each component's top (cells within cavity_rim_tol of its top) across the view: the
  // in-plane axis perpendicular to the viewing direction.
  Eigen::Vector3d fwd = Eigen::Vector3d::UnitZ() - fit.plane.n.z() * fit.plane.n;
  const Eigen::Vector3d lateral = fit.plane.n.cross(fwd.normalized());
  std::vector<std::vector<float>> across(nl);
  for (std::size_t i = 0; i < n; ++i) {
    const int l = labels.id[i];
    if (l < 0) continue;
    const Eigen::Vector3d x = c.points[i].cast<double>();
    if (fit.plane.distance(x) >= hmax[static_cast<std::size_t>(l)] - p.cavity_rim_tol) {
      across[static_cast<std::size_t>(l)].push_back(static_cast<float>(x.dot(lateral)));
    }
  }
  std::vector<float> rim_width(nl, 0.0f);
  for (std::size_t l = 0; l < nl; ++l) {
    if (across[l].size() >= 2) rim_width[l] = quantile(across[l], 0.95) - quantile(across[l], 0.05);
  }
  UnionFind uf(nl);
  for (std::size_t b = 0; b < nl; ++b) {
    if (main_nb[b] < 0 || static_cast<double>(plane_contact[b]) > p.cavity_max_plane_contact * static_cast<double>(perimeter[b])) continue;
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
  compact(labels);
}

void fill_holes(const OrganizedCloud& c, const std::vector<CellClass>& cls, float jump, GridLabels& labels) {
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
  std::vector<int> order(static_cast<std::size_t>(labels.count));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return boxes[static_cast<std::size_t>(a)].cells > boxes[static_cast<std::size_t>(b)].cells;
  });
  std::vector<std::uint8_t> reached;
  std::vector<int> stack;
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
    std::vector<std::size_t> out_cells(static_cast<std::size_t>(labels.count), 0), front(out_cells), links(out_cells);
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
  }
  compact(labels);
}

}  // namespace objrecon::segment::detail
