// Blinn-Phong shading of a render: UV-textured meshes (bilinear texel lookup at the
// perspective-correct surface point of each pixel, smooth vertex normals) and procedural
// patterns, one coloured directional light, ambient light, a specular term, exposure / white
// balance and per-pixel noise (Scene::lighting).
#pragma once

#include <vector>

#include "objrecon/core/mesh.hpp"
#include "objrecon/core/rasterizer.hpp"
#include "objrecon/synth/rng.hpp"
#include "objrecon/synth/scene.hpp"

namespace objrecon::synth {

/// Bilinear lookup in `tex` at texture coordinate (u, v): u to the right, v up (OBJ), so texel
/// (i, j) has its centre at ((i + 0.5) / W, 1 - (j + 0.5) / H). Coordinates are clamped to the
/// texel centres at the border. Returns the colour in 8-bit units (0..255) per channel.
/// Requires a non-empty texture.
[[nodiscard]] Eigen::Vector3f sample_bilinear(const ColorImage& tex, float u, float v);

/// Barycentric coordinates (wa, wb, wc), summing to 1, of the projection of X onto the plane
/// of triangle abc. Degenerate triangles give (1, 0, 0).
[[nodiscard]] Eigen::Vector3d barycentric(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          const Eigen::Vector3d& c, const Eigen::Vector3d& X);

/// A coarse copy of `mesh` by vertex clustering: vertices merged per cubic cell of side
/// `cell_m` (> 0) at their mean, faces that collapse dropped. For shadow casting.
[[nodiscard]] TriangleMesh clustered(const TriangleMesh& mesh, double cell_m);

/// Area-weighted vertex normals (unit; zero for unused vertices), mesh frame.
[[nodiscard]] std::vector<Eigen::Vector3f> vertex_normals(const TriangleMesh& mesh);

/// Colours a render of `objs` (objs[i] is scene.objects[i], render id i + 1) with
/// Scene::lighting and the light direction Scene::light_world (world frame, towards the
/// light). Meshes with UVs and a Material::texture get their texels and smooth normals;
/// the others their pattern and flat face normals. Noise is drawn from `rng`.
[[nodiscard]] ColorImage shade_blinn_phong(const Scene& scene, const Eigen::Isometry3d& T_cam_world,
                                           const RenderResult& view, const std::vector<RenderObject>& objs,
                                           Rng& rng);

}  // namespace objrecon::synth
