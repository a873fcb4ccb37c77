// Private: the reusable per-frame buffers of the geometric segmenter. Every step re-initialises
// the buffers it uses (assign / clear), so nothing carries over between frames except capacity:
// steady-state frames of one size allocate (almost) nothing for them.
#pragma once

#include <cstdint>
#include <vector>

#include "grid_labels.hpp"
#include "objrecon/segment/geometric.hpp"

namespace objrecon::segment::detail {

/// A cell prepared for plane scoring: point, normal and inlier tolerance, in float.
struct PlaneSample {
  Eigen::Vector3f x, n;
  float tol;
};

/// The cells of an organised cloud with depth and a normal, in ascending order, and where each
/// grid row's start in that list (index_normal_cells). The plane fits visit only these.
struct NormalCells {
  std::vector<std::uint32_t> idx;
  std::vector<std::uint32_t> row;  ///< Size height + 1: row v is idx[row[v]] .. idx[row[v + 1] - 1].
};

/// Buffers of make_organized_cloud.
struct CloudScratch {
  std::vector<float> inv, inv_s, ucen, vcen;
  std::vector<Eigen::Vector3f> sp;
};

/// The plane-scoring samples as separate arrays (vectorised scoring).
struct PlaneSoA {
  std::vector<float> x, y, z, nx, ny, nz, tol;
};

/// Buffers of fit_support_plane.
struct PlaneScratch {
  PlaneSoA soa;
  std::vector<PlaneSample> eval, sub;
  std::vector<Eigen::Vector2d> hull_pts;
};

/// Buffers of find_supports.
struct SupportScratch {
  std::vector<PlaneFit> planes;  ///< The primary plane and the planes after it.
  std::size_t plane_count = 0;   ///< Planes in use (the rest keep their capacity).
  std::vector<std::uint8_t> exclude, in;
  std::vector<double> area, hist, smooth;
  std::vector<std::size_t> stack, order, cand_idx, cells, marked;
  std::vector<double> cand_h, cand_a, cand_tol;  ///< Height, area and tolerance per cand_idx entry.
  std::vector<Support> found;  ///< The patches at one histogram peak.
  std::vector<std::vector<std::uint8_t>> spare_masks;  ///< Inlier masks for reuse (supports.cpp).
  std::vector<std::vector<Eigen::Vector2d>> spare_hulls;
};

/// Buffers of make_table.
struct TableScratch {
  std::vector<float> dist, hs, hn, ps, pn, s, m;
  std::vector<std::uint8_t> use;
};

/// Border evidence between two regions: summed link strength and link count (merge_regions).
struct Border {
  double sum = 0.0;
  double count = 0.0;
};

/// A region's neighbours and their borders: a small map with linear search (regions have few
/// neighbours), whose storage is kept from frame to frame.
struct BorderMap {
  std::vector<std::pair<int, Border>> v;
  Border& operator[](int k) {
    for (auto& e : v) {
      if (e.first == k) return e.second;
    }
    v.emplace_back(k, Border{});
    return v.back().second;
  }
  void erase(int k) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (v[i].first == k) {
        v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
        return;
      }
    }
  }
  [[nodiscard]] std::size_t size() const { return v.size(); }
  void clear() { v.clear(); }
  [[nodiscard]] auto begin() const { return v.begin(); }
  [[nodiscard]] auto end() const { return v.end(); }
};

/// A candidate merge of regions a < b with mean border strength `mean`, valid while the regions'
/// versions are va and vb.
struct MergeEntry {
  double mean;
  int a, b;
  unsigned va, vb;
  bool operator<(const MergeEntry& o) const {  // For a min-heap on (mean, a, b).
    if (mean != o.mean) return mean > o.mean;
    return a != o.a ? a > o.a : b > o.b;
  }
};

struct Workspace {
  int width = 0, height = 0;  ///< Grid size that edges was made for.
  OrganizedCloud cloud;
  CloudScratch cloud_scratch;
  NormalCells normal_cells;
  PlaneFit primary;
  PlaneScratch plane_scratch;
  Supports supports;
  SupportScratch support_scratch;
  Table table;
  TableScratch table_scratch;
  // Classification.
  std::vector<CellClass> cls;
  std::vector<float> strength;
  std::vector<Eigen::Vector3f> colour, colour_tmp;
  // Labels and the steps on them.
  GridLabels labels;
  std::vector<std::uint8_t> edges;  ///< edge_flags(width, height).
  UnionFind uf, uf2;
  std::vector<int> size, from, owner, depth, map;
  std::vector<std::size_t> src, front, next;
  std::vector<std::vector<std::size_t>> bucket;
  /// A cell without depth offered by a neighbour (claim_invalid).
  struct Claim {
    std::size_t cell, from;
  };
  std::vector<std::vector<Claim>> items;
  std::vector<BorderMap> adj;  ///< Per region: its neighbours (merge_regions).
  std::vector<MergeEntry> heap;
  std::vector<unsigned> version;
  std::vector<std::size_t> counts, out_cells, front_count, links;
  std::vector<std::vector<float>> heights, across;  ///< Per component (merge_occluded).
  std::vector<int> order;
  std::vector<std::uint8_t> hsame, uniform, reached;
  std::vector<int> int_stack;
  std::vector<std::vector<std::size_t>> cells;  ///< Per component: its cells.
  std::vector<int> top_row;                     ///< Per image column: a component's topmost row.
  std::vector<float> h, a, b, hs;               ///< Per component: heights, footprint coordinates.
  std::vector<double> zsum, nz, min_px;
  std::vector<BBox> cell_box;
  std::vector<std::size_t> votes, support;
  std::vector<char> keep, out;
  // Full-resolution masks.
  std::vector<Instance> cand;    ///< Candidate instances (their masks are reused).
  std::vector<MaskImage> spare;  ///< Masks of earlier results, for reuse.

  /// The 4-neighbour flags of a w x h grid (made once per grid size).
  const std::vector<std::uint8_t>& edge_flags_for(int gw, int gh) {
    if (gw != width || gh != height ||
        edges.size() != static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh)) {
      edges = edge_flags(gw, gh);
      width = gw;
      height = gh;
    }
    return edges;
  }
};

/// make_table into `t`, reusing its capacity and that of `s`.
void make_table_into(const OrganizedCloud& c, const Supports& supports, double cell_angle,
                     const GeometricParams& p, Table& t, TableScratch& s);
/// make_organized_cloud into `c`, reusing its capacity and that of `s`.
void make_organized_cloud_into(const Frame& frame, const CloudParams& p, int threads,
                               OrganizedCloud& c, CloudScratch& s);
/// The cells of `c` with depth and a normal into `out`, reusing its capacity.
void index_normal_cells(const OrganizedCloud& c, NormalCells& out);
/// fit_support_plane into `fit` (exclude may be null: no cell excluded), reusing capacity;
/// `cells` = index_normal_cells(c).
void fit_support_plane_into(const OrganizedCloud& c, const NormalCells& cells, const PlaneParams& p,
                            const std::vector<std::uint8_t>* exclude, PlaneFit& fit,
                            PlaneScratch& s);
/// inlier_hull into fit.hull; pts is scratch.
void inlier_hull_of(const OrganizedCloud& c, PlaneFit& fit, std::vector<Eigen::Vector2d>& pts);
/// find_supports into `out`, reusing capacity; `cells` = index_normal_cells(c).
void find_supports_into(const OrganizedCloud& c, const NormalCells& cells, const PlaneParams& plane,
                        const SupportParams& p,
                        const PlaneFit& primary, double cell_angle,
                        const std::optional<Eigen::Vector3d>& gravity, Supports& out,
                        SupportScratch& s, PlaneScratch& ps);

}  // namespace objrecon::segment::detail
