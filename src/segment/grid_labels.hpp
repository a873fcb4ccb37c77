// Private steps of the geometric segmenter on the cell grid (see geometric.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "objrecon/segment/geometric.hpp"

namespace objrecon::segment::detail {

enum class CellClass : std::uint8_t { Invalid, Plane, Object };

/// Component id per cell, -1 = none; ids are 0..count-1.
struct GridLabels {
  std::vector<int> id;
  int count = 0;
};

/// Watershed on the boundary strength: seeds are depth-continuous regions of object cells with
/// strength < seed_level (at least min_seed_cells); the other object cells join the seed that
/// floods them first in increasing strength. Cells no seed reaches form regions of their own.
[[nodiscard]] GridLabels watershed_regions(const OrganizedCloud& c, const std::vector<CellClass>& cls,
                                           const std::vector<float>& strength, const GeometricParams& p);
/// Merges adjacent regions whose depth-continuous shared border has mean strength < merge_level.
void merge_regions(const OrganizedCloud& c, const std::vector<CellClass>& cls, const std::vector<float>& strength,
                   const GeometricParams& p, GridLabels& labels);
/// Drops components that are too small or not supported by the plane; renumbers the rest.
void filter_components(const OrganizedCloud& c, const PlaneFit& fit, const GeometricParams& p, GridLabels& labels);
/// Merges a component B into a component A when B touches (almost) no plane cell, A is B's main
/// neighbour (also across up to 4 cells without depth or component), and A lies in front of B
/// along their border: the inside of a cup seen over its rim, a surface seen through a gap.
void merge_occluded(const OrganizedCloud& c, const std::vector<CellClass>& cls, const PlaneFit& fit,
                    const GeometricParams& p, GridLabels& labels);
/// Gives each component the non-plane, unlabelled cells it encloses, and the components it
/// encloses that are nowhere in front of it (by more than the depth jump `jump`).
void fill_holes(const OrganizedCloud& c, const std::vector<CellClass>& cls, float jump, GridLabels& labels);
/// Full-resolution masks: interior pixels copy their cell, border pixels pick the neighbouring
/// component of closest depth (or none). Sorted by decreasing score.
[[nodiscard]] std::vector<Instance> full_resolution_instances(const Frame& f, const OrganizedCloud& c,
                                                              const PlaneFit& fit, const GeometricParams& p,
                                                              const GridLabels& labels);

}  // namespace objrecon::segment::detail
