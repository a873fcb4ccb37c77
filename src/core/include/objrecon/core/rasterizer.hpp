// CPU z-buffer rasteriser: posed triangle meshes -> per-pixel depth, owner id, normal, face.
#pragma once

#include <cstdint>
#include <vector>

#include "objrecon/core/mesh.hpp"
#include "objrecon/core/types.hpp"

namespace objrecon {

/// One mesh placed in the camera frame. `mesh` must outlive the render call.
struct RenderObject {
  const TriangleMesh* mesh = nullptr;
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();  ///< Object -> camera, metres.
  std::uint16_t id = 1;  ///< Written to RenderResult::owner; 0 is reserved for "nothing".
};

/// Rasteriser parameters.
struct RasterParams {
  int width = 640;     ///< Output width, pixels (> 0).
  int height = 480;    ///< Output height, pixels (> 0).
  double near = 1e-3;  ///< Near plane, metres (> 0). Triangles are clipped to z >= near.
  /// Throws std::invalid_argument naming the bad value.
  void validate() const;
};

/// What each pixel sees. Every image is width x height.
struct RenderResult {
  DepthImage depth;               ///< z of the nearest surface along the pixel ray, metres; 0 = nothing.
  LabelImage owner;               ///< RenderObject::id of that surface; 0 = nothing.
  Image<Eigen::Vector3f> normal;  ///< Camera-frame unit face normal (CCW winding); 0 = nothing.
  Image<std::int32_t> triangle;   ///< Face index in the owner's mesh; -1 = nothing.
};

/// Renders `objects` through `K` (skew included) with a z-buffer.
///
/// Conventions: pixel (u, v) samples the ray through the integer coordinate (u, v), the same
/// coordinate that backproject(K, u, v, z) uses. Depth is exact per pixel: the intersection of
/// that ray with the triangle's plane (1/z is affine in (u, v)), not an interpolated vertex
/// depth. Both windings are drawn (no back-face culling); the normal keeps the mesh's CCW
/// orientation, so it points away from the camera where a back face is seen. Triangles are
/// clipped against the plane z = near (the part behind it is dropped). A pixel on a shared edge
/// is covered by both triangles (inclusive edge test), so closed meshes render without cracks;
/// ties in depth keep the earlier object / face. Throws std::invalid_argument on a null mesh, id 0,
/// a face index out of range, or invalid intrinsics / parameters.
[[nodiscard]] RenderResult render(const std::vector<RenderObject>& objects, const Intrinsics& K,
                                  const RasterParams& params);

}  // namespace objrecon
