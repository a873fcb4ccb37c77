// Component filtering: size, support, height band, furniture (private step, see grid_labels.hpp).
#include <algorithm>
#include <cmath>

#include "grid_labels.hpp"
#include "workspace.hpp"

namespace objrecon::segment::detail {

namespace {

// A component's fit over support k: base and top heights (2 % and 98 % quantiles, metres) and
// the fraction of its sampled cells (every third cell in both directions) within `margin`
// (metres) of k's hull.
struct Rest {
  float base = 0.0f, top = 0.0f;
  double inside = 0.0;
};

Rest rest_on(const OrganizedCloud& c, const Table& table, const std::vector<std::size_t>& cells,
             std::size_t k, double margin, std::vector<float>& h) {
  Rest r;
  h.clear();
  std::size_t in = 0, sampled = 0;
  const PlaneFit& f = table.fit_of(k);
  const auto w = static_cast<std::size_t>(c.width);
  for (const std::size_t i : cells) {
    h.push_back(table.height_over(i, k, c.points[i]));
    if ((i % w) % 3 != 0 || (i / w) % 3 != 0) continue;
    ++sampled;
    in += f.hull_depth(f.to_plane(c.points[i].cast<double>())) > -margin;
  }
  r.base = quantile(h, 0.02);
  r.top = quantile(h, 0.98);
  r.inside = sampled == 0 ? 0.0 : static_cast<double>(in) / static_cast<double>(sampled);
  return r;
}

bool stands(const Rest& r, const GeometricParams& p) {
  return r.inside >= p.min_inside_fraction && r.base <= p.max_base_height && r.top <= p.max_height;
}

}  // namespace

void filter_components(const OrganizedCloud& c, const Table& table, const GeometricParams& p,
                       GridLabels& labels, Workspace& ws) {
  const auto nl = static_cast<std::size_t>(labels.count);
  const std::size_t ns = table.count();
  std::vector<std::vector<std::size_t>>& cells = ws.cells;
  if (cells.size() < nl) cells.resize(nl);
  for (auto& x : cells) x.clear();
  std::vector<double>& zsum = ws.zsum;
  zsum.assign(nl, 0.0);
  // The support of each component: the one beneath most of its cells.
  std::vector<std::size_t>&votes = ws.votes, &support = ws.support;
  votes.assign(nl * std::max<std::size_t>(ns, 1), 0);
  support.assign(nl, 0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int l = labels.id[i];
    if (l < 0) continue;
    cells[static_cast<std::size_t>(l)].push_back(i);
    zsum[static_cast<std::size_t>(l)] += c.points[i].z();
    if (table.found())
      ++votes[static_cast<std::size_t>(l) * ns + static_cast<std::size_t>(table.support[i])];
  }
  for (std::size_t l = 0; l < nl && table.found(); ++l) {
    for (std::size_t k = 1; k < ns; ++k) {
      if (votes[l * ns + k] > votes[l * ns + support[l]]) support[l] = k;
    }
  }
  const double cell_px = static_cast<double>(c.step) * c.step;
  std::vector<char>& keep = ws.keep;
  keep.assign(nl, 0);
  for (std::size_t l = 0; l < nl; ++l) {
    const auto n = static_cast<double>(cells[l].size());
    if (n * cell_px < p.min_pixels_at(zsum[l] / std::max(n, 1.0))) continue;
    if (table.found()) {
      const Rest r = rest_on(c, table, cells[l], support[l], p.hull_margin, ws.h);
      if (!stands(r, p)) {
        // Floating above that support, it may stand on a higher one whose visible hull ends
        // within occluded_support_reach of it, its base on that board: the object hides the part
        // of the board it stands on (at the back of a desk or shelf), so its cells fell through
        // to a lower support.
        bool found = false;
        for (std::size_t k = ns; r.base > p.max_base_height && k-- > support[l] + 1;) {
          const Rest o = rest_on(c, table, cells[l], k, p.occluded_support_reach, ws.h);
          if (std::abs(o.base) > p.occluded_base_tol || !stands(o, p)) continue;
          support[l] = k;
          found = true;
          break;
        }
        if (!found) continue;
      }
    }
    keep[l] = 1;
  }
  if (table.found()) {
    furniture(c, table, p, labels, support, keep, ws);
    for (std::size_t l = 0; l < nl; ++l) keep[l] = keep[l] && !ws.out[l];
  }
  for (int& x : labels.id) {
    if (x >= 0 && !keep[static_cast<std::size_t>(x)]) x = -1;
  }
  compact(labels, ws.map);
}

}  // namespace objrecon::segment::detail
