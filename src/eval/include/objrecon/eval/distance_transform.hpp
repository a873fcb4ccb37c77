// Exact Euclidean distance transform of binary masks, and contour bands derived from it.
#pragma once

#include "objrecon/core/types.hpp"

namespace objrecon::eval {

/// Euclidean distance in pixels from every pixel to the nearest non-zero pixel of `mask`
/// (0 on the mask itself); +infinity everywhere when the mask is empty. Exact (separable
/// lower-envelope-of-parabolas algorithm, O(width x height)).
[[nodiscard]] Image<float> distance_transform(const MaskImage& mask);

/// Contour of a mask: the non-zero pixels with a 4-neighbour that is zero. Neighbours outside
/// the image do not count, so the image border is not a contour.
[[nodiscard]] MaskImage mask_contour(const MaskImage& mask);

/// Pixels (inside or outside the mask) within `radius` pixels (Euclidean) of mask_contour(mask).
/// Throws std::invalid_argument when radius is negative or not finite.
[[nodiscard]] MaskImage contour_band(const MaskImage& mask, double radius);

}  // namespace objrecon::eval
