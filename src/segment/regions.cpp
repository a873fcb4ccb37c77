// Watershed regions and their agglomerative merging (private steps, see grid_labels.hpp).
#include <algorithm>
#include <cmath>

#include "grid_labels.hpp"
#include "workspace.hpp"

namespace objrecon::segment::detail {

namespace {

// Border evidence between neighbouring cells: their boundary strengths, and the inverse-depth
// step relative to the depth-jump threshold (2 at the threshold: a depth jump).
// A step beyond max_step (metres) counts as a full jump whatever the depth.
float link_strength(const OrganizedCloud& c, const std::vector<float>& strength, std::size_t a, std::size_t b,
                    float jump, float max_step) {
  const float za = c.points[a].z(), zb = c.points[b].z();
  const float step = std::abs(za - zb) > max_step ? 2.0f : std::abs(1.0f / za - 1.0f / zb) * (2.0f / jump);
  return std::max({strength[a], strength[b], step});
}

// Neighbouring depths on one surface: depth_continuous and no step beyond max_step (metres).
bool continuous(float za, float zb, float jump, float max_step) {
  return depth_continuous(za, zb, jump) && std::abs(za - zb) <= max_step;
}

}  // namespace

void watershed_regions(const OrganizedCloud& c, const std::vector<CellClass>& cls, const std::vector<float>& strength,
                       const GeometricParams& p, Workspace& ws) {
  const std::size_t n = c.size();
  const float jump = p.cloud.depth_jump_at_1m;
  const auto max_step = static_cast<float>(p.max_depth_step);
  const auto seed_level = static_cast<float>(p.seed_level);
  const int w = c.width;
  auto linked = [&](std::size_t a, std::size_t b) {
    return cls[b] == CellClass::Object && continuous(c.points[a].z(), c.points[b].z(), jump, max_step);
  };
  // Seeds: cells of low strength joined by links of low strength.
  UnionFind& uf = ws.uf;
  uf.reset(n);
  auto is_seed = [&](std::size_t i) { return cls[i] == CellClass::Object && strength[i] < seed_level; };
  auto seed_link = [&](std::size_t a, std::size_t b) {
    return is_seed(b) && link_strength(c, strength, a, b, jump, max_step) < seed_level;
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
  std::vector<int>& size = ws.size;
  size.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (is_seed(i)) ++size[static_cast<std::size_t>(uf.find(static_cast<int>(i)))];
  }
  GridLabels& g = ws.labels;
  g.id.assign(n, -1);
  g.count = 0;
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
    const float x = link_strength(c, strength, i, j, jump, max_step);
    return std::min(kLevels - 1, static_cast<int>(x * (static_cast<float>(kLevels) / kMax)));
  };
  std::vector<std::vector<std::size_t>>& bucket = ws.bucket;
  bucket.resize(kLevels);
  for (auto& q : bucket) q.clear();
  std::vector<int>& from = ws.from;  // Label offered to a queued cell.
  from.assign(n, -1);
  const std::vector<std::uint8_t>& edges = ws.edge_flags_for(w, c.height);
  auto offer = [&](std::size_t i, int cur) {
    std::size_t nb[4];
    const int nn = neighbours4(i, static_cast<std::size_t>(w), edges[i], nb);
    for (int k = 0; k < nn; ++k) {
      const std::size_t j = nb[k];
      if (g.id[j] >= 0 || from[j] >= 0 || !linked(i, j)) continue;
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
  UnionFind& rest = ws.uf2;
  rest.reset(n);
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
  compact(g, ws.map);
}

void merge_regions(const OrganizedCloud& c, const std::vector<CellClass>& cls, const std::vector<float>& strength,
                   const GeometricParams& p, GridLabels& labels, Workspace& ws) {
  (void)cls;
  const float jump = p.cloud.depth_jump_at_1m;
  const auto max_step = static_cast<float>(p.max_depth_step);
  const auto nl = static_cast<std::size_t>(labels.count);
  std::vector<BorderMap>& adj = ws.adj;
  if (adj.size() < nl) adj.resize(nl);
  for (auto& m : adj) m.clear();
  auto visit = [&](std::size_t a, std::size_t b) {
    const int la = labels.id[a], lb = labels.id[b];
    if (la < 0 || lb < 0 || la == lb) return;
    const double s = std::min(2.0f, link_strength(c, strength, a, b, jump, max_step));
    for (const auto& [x, y] : {std::pair<int, int>{la, lb}, std::pair<int, int>{lb, la}}) {
      Border& e = adj[static_cast<std::size_t>(x)][y];
      e.sum += s;
      e.count += 1.0;
    }
  };
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const std::size_t i = c.index(u, v);
      if (u + 1 < c.width) visit(i, i + 1);
      if (v + 1 < c.height) visit(i, i + static_cast<std::size_t>(c.width));
    }
  }
  // Agglomerative merging, weakest border first; the border of a merged region is the union of
  // its parts' borders, so fragments of one textured object merge before their joint border with
  // a neighbour is judged as a whole.
  std::vector<unsigned>& version = ws.version;
  version.assign(nl, 0);
  // A min-heap on (mean, a, b), as std::priority_queue keeps it.
  std::vector<MergeEntry>& heap = ws.heap;
  heap.clear();
  auto push = [&](int a, int b, const Border& e) {
    const double mean = e.sum / e.count;
    if (mean < p.merge_level) {
      heap.push_back({mean, std::min(a, b), std::max(a, b), version[static_cast<std::size_t>(std::min(a, b))],
                      version[static_cast<std::size_t>(std::max(a, b))]});
      std::push_heap(heap.begin(), heap.end());
    }
  };
  for (std::size_t a = 0; a < nl; ++a) {
    for (const auto& [b, e] : adj[a]) {
      if (static_cast<int>(a) < b) push(static_cast<int>(a), b, e);
    }
  }
  std::vector<std::size_t>& cells = ws.counts;
  cells.assign(nl, 0);
  for (int x : labels.id) {
    if (x >= 0) ++cells[static_cast<std::size_t>(x)];
  }
  UnionFind& uf = ws.uf;
  uf.reset(nl);
  // Folds region `gone` into `keep`, joining their borders.
  auto fold = [&](int keep, int gone) {
    auto& ak = adj[static_cast<std::size_t>(keep)];
    auto& ag = adj[static_cast<std::size_t>(gone)];
    ak.erase(gone);
    for (const auto& [o, e] : ag) {
      if (o == keep) continue;
      Border& m = ak[o];
      m.sum += e.sum;
      m.count += e.count;
      auto& ao = adj[static_cast<std::size_t>(o)];
      ao.erase(gone);
      ao[keep] = m;
    }
    ag.clear();
    uf.parent[static_cast<std::size_t>(gone)] = keep;
    cells[static_cast<std::size_t>(keep)] += cells[static_cast<std::size_t>(gone)];
    cells[static_cast<std::size_t>(gone)] = 0;
    ++version[static_cast<std::size_t>(keep)];
    ++version[static_cast<std::size_t>(gone)];
  };
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end());
    const MergeEntry top = heap.back();
    heap.pop_back();
    const auto ua = static_cast<std::size_t>(top.a), ub = static_cast<std::size_t>(top.b);
    if (top.va != version[ua] || top.vb != version[ub]) continue;
    // Keep the region with more neighbours; fold the other into it.
    const int keep = adj[ua].size() >= adj[ub].size() ? top.a : top.b;
    fold(keep, keep == top.a ? top.b : top.a);
    for (const auto& [o, e] : adj[static_cast<std::size_t>(keep)]) push(keep, o, e);
  }
  // Regions too small to be kept on their own (a label band on a thin marker, a patch between
  // creases) join the neighbour of weakest mean border, unless depth jumps cut them off all round.
  const double cell_px = static_cast<double>(c.step) * static_cast<double>(c.step);
  std::vector<int>& order = ws.order;
  order.clear();
  for (std::size_t r = 0; r < nl; ++r) {
    if (cells[r] > 0 && static_cast<double>(cells[r]) * cell_px < static_cast<double>(p.min_pixels)) {
      order.push_back(static_cast<int>(r));
    }
  }
  // Increasing size, ties in increasing id (a stable sort of the increasing ids, without its buffer).
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const std::size_t ca = cells[static_cast<std::size_t>(a)], cb = cells[static_cast<std::size_t>(b)];
    return ca != cb ? ca < cb : a < b;
  });
  for (const int r : order) {
    const auto ur = static_cast<std::size_t>(r);
    if (cells[ur] == 0 || static_cast<double>(cells[ur]) * cell_px >= static_cast<double>(p.min_pixels)) continue;
    int best = -1;
    double best_mean = 1.9;  // Below 2: some depth-continuous border.
    for (const auto& [o, e] : adj[ur]) {
      const double mean = e.sum / e.count;
      if (mean < best_mean || (mean == best_mean && o < best)) {
        best_mean = mean;
        best = o;
      }
    }
    if (best >= 0) fold(best, r);
  }
  for (int& x : labels.id) {
    if (x >= 0) x = uf.find(x);
  }
  compact(labels, ws.map);
}

}  // namespace objrecon::segment::detail
