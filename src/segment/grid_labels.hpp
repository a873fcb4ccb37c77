// Private steps of the geometric segmenter on the cell grid (see geometric.hpp).
#pragma once

#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "objrecon/segment/geometric.hpp"

namespace objrecon::segment::detail {

enum class CellClass : std::uint8_t { Invalid, Plane, Object };

struct Workspace;  // workspace.hpp: the reusable buffers of the steps below.

/// The support surfaces: the reference support's plane (`fit`, normal = up) plus, per cell, the
/// height of the support beneath the cell over that plane (the reference support's smooth local
/// offset for a sensor warp or a bent board; the plane of another support).
struct Table {
  const PlaneFit* fit = nullptr;        ///< Reference support; null or !found: no table.
  const Supports* supports = nullptr;   ///< Every support (fit is one of them).
  std::vector<float> offset;      ///< Per cell: local support height over the reference plane, metres.
  std::vector<float> height;      ///< Per valid cell: height over its local support, metres.
  std::vector<int> support;       ///< Per cell: index of the support beneath it (0 when one support).
  std::vector<float> ref_local;   ///< Per cell: the reference support's local offset (box mean).
  std::vector<std::uint8_t> wall; ///< Per cell: 1 on a wall (background).
  double cell_angle = 0;          ///< Grid step / focal length (rad), for cell areas.
  [[nodiscard]] bool found() const { return fit != nullptr && fit->found; }
  [[nodiscard]] std::size_t count() const { return supports == nullptr ? 0 : supports->supports.size(); }
  [[nodiscard]] const PlaneFit& fit_of(std::size_t k) const { return supports->supports[k].fit; }
  /// Height of cell point x (cell i) over support k, metres.
  [[nodiscard]] float height_over(std::size_t i, std::size_t k, const Eigen::Vector3f& x) const {
    if (support[i] == static_cast<int>(k)) return height[i];
    const double h = fit_of(k).plane.distance(x.cast<double>());
    return static_cast<float>(k == supports->reference ? h - ref_local[i] : h);
  }
  /// Whether a point at depth z and height h over the plane (before the local offset of cell i)
  /// lies on or below the table.
  [[nodiscard]] bool on_table(std::size_t i, double h, double z, const GeometricParams& p) const {
    return found() && h - offset[i] < p.table_tol_abs + p.table_tol_quad * z * z;
  }
};

/// Local support per cell: the highest support that the cell is on or above and whose hull
/// (grown by hull_margin) holds its projection; else the highest it is on or above; else the
/// lowest. The reference support's local offset is the normalised box mean (table_window cells)
/// of the plane distances of its inliers, refined once without the cells then off the table.
[[nodiscard]] Table make_table(const OrganizedCloud& c, const Supports& s, double cell_angle, const GeometricParams& p);

/// Component id per cell, -1 = none; ids are 0..count-1.
struct GridLabels {
  std::vector<int> id;
  int count = 0;
};

struct UnionFind {
  std::vector<int> parent;
  UnionFind() = default;
  explicit UnionFind(std::size_t n) { reset(n); }
  /// n singletons, reusing the capacity.
  void reset(std::size_t n) {
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0);
  }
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

// Renumbers ids (skipping -1) to 0..n-1 in order of first appearance; `map` is scratch.
inline void compact(GridLabels& g, std::vector<int>& map) {
  map.assign(static_cast<std::size_t>(std::max(g.count, 0)), -1);
  int next = 0;
  for (int& x : g.id) {
    if (x < 0) continue;
    int& m = map[static_cast<std::size_t>(x)];
    if (m < 0) m = next++;
    x = m;
  }
  g.count = next;
}
inline void compact(GridLabels& g) {
  std::vector<int> map;
  compact(g, map);
}

// Fraction-th order statistic of v (v is reordered).
inline float quantile(std::vector<float>& v, double fraction) {
  const auto k = static_cast<std::size_t>(fraction * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// Which 4-neighbours each cell of a w x h grid has (bits: 1 right, 2 left, 4 down, 8 up), so that
/// flood fills need no divisions.
inline std::vector<std::uint8_t> edge_flags(int w, int h) {
  std::vector<std::uint8_t> f(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      f[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)] =
          static_cast<std::uint8_t>((u + 1 < w ? 1 : 0) | (u > 0 ? 2 : 0) | (v + 1 < h ? 4 : 0) | (v > 0 ? 8 : 0));
    }
  }
  return f;
}

/// The 4-neighbours of cell i (row stride w) that `flags` (from edge_flags) allows; returns how many.
inline int neighbours4(std::size_t i, std::size_t w, std::uint8_t flags, std::size_t* out) {
  int k = 0;
  if (flags & 1) out[k++] = i + 1;
  if (flags & 2) out[k++] = i - 1;
  if (flags & 4) out[k++] = i + w;
  if (flags & 8) out[k++] = i - w;
  return k;
}

/// Watershed on the boundary strength: seeds are depth-continuous regions of object cells with
/// strength < seed_level (at least min_seed_cells); the other object cells join the seed that
/// floods them first in increasing strength. Cells no seed reaches form regions of their own.
/// The regions go to ws.labels.
void watershed_regions(const OrganizedCloud& c, const std::vector<CellClass>& cls, const std::vector<float>& strength,
                       const GeometricParams& p, Workspace& ws);
/// Merges adjacent regions whose depth-continuous shared border has mean strength < merge_level.
void merge_regions(const OrganizedCloud& c, const std::vector<CellClass>& cls, const std::vector<float>& strength,
                   const GeometricParams& p, GridLabels& labels, Workspace& ws);
/// Drops components that are too small (GeometricParams::min_pixels_at their mean depth), not
/// standing on a support (hull, base and top heights; the support beneath most cells first, then
/// one hidden under the component, see occluded_support_reach) or furniture; renumbers the
/// rest.
void filter_components(const OrganizedCloud& c, const Table& table, const GeometricParams& p, GridLabels& labels,
                       Workspace& ws);
/// Components (of those with check[l]) that are furniture or background, standing on support
/// support[l]: they span supports, are thin and tall, or are large planar segments (see
/// GeometricParams); the answer (1 = furniture, per component) goes to ws.out.
void furniture(const OrganizedCloud& c, const Table& table, const GeometricParams& p, const GridLabels& labels,
               const std::vector<std::size_t>& support, const std::vector<char>& check, Workspace& ws);
/// Merges a container's inside B into its outside A: B rests on no table cell (at most
/// cavity_max_plane_contact of its perimeter touches the table at B's depth), A is B's main
/// neighbour (also across up to 4 cells without depth or component) and lies in front of B along
/// their border, the tops are level (cavity_rim_tol) and B's top is as wide (cavity_min_rim_ratio).
void merge_occluded(const OrganizedCloud& c, const std::vector<CellClass>& cls, const Table& table,
                    const GeometricParams& p, GridLabels& labels, Workspace& ws);
/// Colour watershed into the cells without depth (up to invalid_reach steps): each is claimed by
/// the neighbouring component, or by the background (table, unlabelled cells), whose colour
/// (`colour`, per cell) is closest.
void claim_invalid(const OrganizedCloud& c, const std::vector<CellClass>& cls, const std::vector<Eigen::Vector3f>& colour,
                   const GeometricParams& p, GridLabels& labels, Workspace& ws);
/// Gives each component the non-plane, unlabelled cells it encloses, the connected patches of
/// support cells it encloses whose image-plane area (cell side z * cell_angle) is at least
/// support_hole_min_area (m^2; infinite: none), and the components it encloses that are nowhere
/// in front of it (by more than the depth jump `jump`).
void fill_holes(const OrganizedCloud& c, const std::vector<CellClass>& cls, float jump, double support_hole_min_area,
                double cell_angle, GridLabels& labels, Workspace& ws);
/// Full-resolution masks: interior pixels copy their cell, border pixels pick the neighbouring
/// component of closest depth (or none). Sorted by decreasing score, into `out` (its masks and
/// those of earlier frames, kept in ws, are reused).
void full_resolution_instances(const Frame& f, const OrganizedCloud& c, const Table& table, const GeometricParams& p,
                               const GridLabels& labels, Workspace& ws, std::vector<Instance>& out);

}  // namespace objrecon::segment::detail
