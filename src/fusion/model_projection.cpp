#include "objrecon/fusion/model_projection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "objrecon/core/camera.hpp"

namespace objrecon::fusion {
namespace {

/// Trilinear distance at grid coordinates g (voxel units); nullopt unless all 8 voxels have
/// at least min_weight.
std::optional<float> sample(const SdfGrid& grid, const Eigen::Vector3d& g, float min_weight) {
  const int i = static_cast<int>(std::floor(g.x())), j = static_cast<int>(std::floor(g.y())),
            k = static_cast<int>(std::floor(g.z()));
  if (i < 0 || j < 0 || k < 0 || i + 1 >= grid.nx || j + 1 >= grid.ny || k + 1 >= grid.nz) return std::nullopt;
  const float fx = static_cast<float>(g.x() - i), fy = static_cast<float>(g.y() - j), fz = static_cast<float>(g.z() - k);
  const std::size_t sx = 1, sy = static_cast<std::size_t>(grid.nx), sz = sy * static_cast<std::size_t>(grid.ny);
  const std::size_t base = grid.index(i, j, k);
  float c[8];
  for (int n = 0; n < 8; ++n) {
    const std::size_t idx = base + ((n & 1) ? sx : 0) + ((n & 2) ? sy : 0) + ((n & 4) ? sz : 0);
    if (grid.weight[idx] < min_weight) return std::nullopt;
    c[n] = grid.sdf[idx];
  }
  const float x0 = c[0] + fx * (c[1] - c[0]), x1 = c[2] + fx * (c[3] - c[2]);
  const float x2 = c[4] + fx * (c[5] - c[4]), x3 = c[6] + fx * (c[7] - c[6]);
  const float y0 = x0 + fy * (x1 - x0), y1 = x2 + fy * (x3 - x2);
  return y0 + fz * (y1 - y0);
}

/// Pixel box [u0, u1) x [v0, v1) that holds the projection of the grid (the whole image when
/// the grid reaches behind the camera).
BBox grid_box(const SdfGrid& g, const Eigen::Isometry3d& T_cam_model, const Intrinsics& K, int w, int h,
              double min_depth) {
  BBox b{w, h, 0, 0};
  for (int n = 0; n < 8; ++n) {
    const Eigen::Vector3d corner =
        g.origin + g.voxel_size * Eigen::Vector3d((n & 1) ? g.nx - 1 : 0, (n & 2) ? g.ny - 1 : 0, (n & 4) ? g.nz - 1 : 0);
    const Eigen::Vector3d pc = T_cam_model * corner;
    if (pc.z() <= min_depth) return {0, 0, w, h};
    const Eigen::Vector2d uv = project(K, pc);
    b.u0 = std::min(b.u0, static_cast<int>(std::floor(uv.x())));
    b.v0 = std::min(b.v0, static_cast<int>(std::floor(uv.y())));
    b.u1 = std::max(b.u1, static_cast<int>(std::ceil(uv.x())) + 1);
    b.v1 = std::max(b.v1, static_cast<int>(std::ceil(uv.y())) + 1);
  }
  return {std::max(0, b.u0), std::max(0, b.v0), std::min(w, b.u1), std::min(h, b.v1)};
}

/// Depth (camera z) of the first surface of the grid along the ray o + z d (grid coordinates,
/// d has the direction of the camera ray of unit depth), or 0 for none.
double cast(const SdfGrid& grid, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double metres_per_z,
            const ProjectionParams& p) {
  // Slab intersection with the box of voxel centres [0, n-1].
  double z0 = p.min_depth, z1 = std::numeric_limits<double>::infinity();
  const double n[3] = {static_cast<double>(grid.nx - 1), static_cast<double>(grid.ny - 1),
                       static_cast<double>(grid.nz - 1)};
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < 0 || o[a] > n[a]) return 0;
      continue;
    }
    double ta = -o[a] / d[a], tb = (n[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    z0 = std::max(z0, ta);
    z1 = std::min(z1, tb);
  }
  if (!(z0 < z1)) return 0;
  const double vs = grid.voxel_size;
  const double unknown_step = 3 * vs / metres_per_z;  // < a truncation band of >= 4 voxels
  const double min_step = 0.5 * vs / metres_per_z;
  const float near_band = static_cast<float>(2 * vs);
  bool has_prev = false;  // the previous sample was observed, with distance prev
  float prev = 0;
  double z_prev = z0;
  for (double z = z0; z <= z1; ) {
    const Eigen::Vector3d g = o + z * d;
    // The nearest voxel first: unobserved or well in front of the surface needs no trilinear sample.
    const bool in = g.x() > -0.5 && g.y() > -0.5 && g.z() > -0.5;  // then truncation rounds
    const int i = in ? static_cast<int>(g.x() + 0.5) : -1, j = in ? static_cast<int>(g.y() + 0.5) : -1,
              k = in ? static_cast<int>(g.z() + 0.5) : -1;
    if (in && i < grid.nx && j < grid.ny && k < grid.nz) {
      const std::size_t idx = grid.index(i, j, k);
      if (grid.weight[idx] < p.min_weight) {
        has_prev = false;
        z_prev = z;
        z += unknown_step;
        continue;
      }
      if (grid.sdf[idx] > near_band) {
        has_prev = true;
        prev = grid.sdf[idx];
        z_prev = z;
        z += std::max(min_step, 0.8 * static_cast<double>(grid.sdf[idx] - 0.5f * near_band) / metres_per_z);
        continue;
      }
    }
    const std::optional<float> s = sample(grid, g, p.min_weight);
    if (s && *s <= 0) {
      if (has_prev && prev > 0) return z_prev + (z - z_prev) * static_cast<double>(prev / (prev - *s));
      return z;  // entered observed inside space
    }
    has_prev = s.has_value();
    prev = s.value_or(0.0f);
    z_prev = z;
    z += s ? std::max(min_step, 0.8 * static_cast<double>(*s) / metres_per_z) : unknown_step;
  }
  return 0;
}

}  // namespace

void ProjectionParams::validate() const {
  auto bad = [](const char* m) { throw std::invalid_argument(std::string("ProjectionParams: ") + m); };
  if (!(min_weight > 0)) bad("min_weight must be > 0");
  if (!(depth_tolerance > 0)) bad("depth_tolerance must be > 0");
  if (!(min_depth > 0)) bad("min_depth must be > 0");
  if (stride < 1 || stride > 8) bad("stride must be in 1..8");
  if (grow_px < 0) bad("grow_px must be >= 0");
  if (!(grow_tolerance > 0)) bad("grow_tolerance must be > 0");
}

ProjectedMasks project_models(const std::vector<ProjectableModel>& models, const Intrinsics& K, int width, int height,
                              const Eigen::Isometry3d& T_world_cam, const DepthImage* frame_depth,
                              const ProjectionParams& params) {
  params.validate();
  K.validate();
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535)
    throw std::invalid_argument("project_models: image size must be 1..65535 on each side");
  if (frame_depth && !frame_depth->same_size(width, height))
    throw std::invalid_argument("project_models: frame depth differs in size from the image");
  ProjectedMasks out;
  out.owner = LabelImage(width, height, 0);
  out.depth = DepthImage(width, height, 0.0f);
  std::vector<std::size_t> slot(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    const ProjectableModel& M = models[m];
    if (!M.grid) throw std::invalid_argument("project_models: model without a grid");
    if (M.object_id <= 0 || M.object_id > 65535) throw std::invalid_argument("project_models: object id must be 1..65535");
    const SdfGrid& g = *M.grid;
    if (g.size() == 0 || g.nx < 2 || g.ny < 2 || g.nz < 2) continue;
    const Eigen::Isometry3d T_cam_model = T_world_cam.inverse() * M.T_world_model;
    const Eigen::Isometry3d T_model_cam = T_cam_model.inverse();
    // The ray in grid coordinates: origin + z * dir, z = camera depth.
    const Eigen::Vector3d o = (T_model_cam.translation() - g.origin) / g.voxel_size;
    const BBox b = grid_box(g, T_cam_model, K, width, height, params.min_depth);
    const int st = params.stride, half = st / 2;
    for (int v0 = b.v0 - b.v0 % st; v0 < b.v1; v0 += st)
      for (int u0 = b.u0 - b.u0 % st; u0 < b.u1; u0 += st) {
        // One ray through the centre of the stride x stride block fills the block.
        const Eigen::Vector3d ray = pixel_ray(K, std::min(u0 + half, width - 1), std::min(v0 + half, height - 1));
        const Eigen::Vector3d d = T_model_cam.linear() * ray / g.voxel_size;
        const double z = cast(g, o, d, ray.norm(), params);
        if (z <= 0) continue;
        for (int v = v0; v < std::min(v0 + st, height); ++v)
          for (int u = u0; u < std::min(u0 + st, width); ++u) {
            float& zb = out.depth.at(u, v);
            if (zb > 0 && zb <= z) continue;
            zb = static_cast<float>(z);
            out.owner.at(u, v) = static_cast<std::uint16_t>(M.object_id);
          }
      }
  }
  if (frame_depth) {
    // The models lack the few pixels next to each contour that VJTR drops: grow every model's
    // pixels into free neighbours whose measured depth continues its surface.
    for (int pass = 0; pass < params.grow_px; ++pass) {
      const LabelImage owner = out.owner;
      const DepthImage depth = out.depth;
      for (int v = 0; v < height; ++v)
        for (int u = 0; u < width; ++u) {
          if (owner.at(u, v)) continue;
          const float zm = frame_depth->at(u, v);
          if (!(zm > 0)) continue;
          for (int k = 0; k < 8; ++k) {
            static constexpr int du[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dv[8] = {0, 0, 1, -1, 1, -1, 1, -1};
            const int x = u + du[k], y = v + dv[k];
            if (!owner.inside(x, y) || !owner.at(x, y) || std::abs(zm - depth.at(x, y)) > params.grow_tolerance) continue;
            out.owner.at(u, v) = owner.at(x, y);
            out.depth.at(u, v) = zm;
            break;
          }
        }
    }
    for (std::size_t i = 0; i < out.owner.size(); ++i) {
      const float zm = frame_depth->data[i];
      if (out.owner.data[i] && zm > 0 && std::abs(zm - out.depth.data[i]) > params.depth_tolerance) {
        out.owner.data[i] = 0;
        out.depth.data[i] = 0;
      }
    }
  }
  // One instance per model, in input order.
  std::vector<long> index_of(65536, -1);
  for (std::size_t m = 0; m < models.size(); ++m) {
    ProjectedInstance pi;
    pi.object_id = models[m].object_id;
    pi.class_id = models[m].class_id;
    pi.class_name = models[m].class_name;
    index_of[static_cast<std::size_t>(pi.object_id)] = static_cast<long>(out.instances.size());
    out.instances.push_back(std::move(pi));
  }
  for (auto& pi : out.instances) {
    pi.mask = MaskImage(width, height, 0);
    pi.box = {width, height, 0, 0};
  }
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::uint16_t id = out.owner.at(u, v);
      if (!id || index_of[id] < 0) continue;
      ProjectedInstance& pi = out.instances[static_cast<std::size_t>(index_of[id])];
      pi.mask.at(u, v) = 1;
      ++pi.pixels;
      pi.box = {std::min(pi.box.u0, u), std::min(pi.box.v0, v), std::max(pi.box.u1, u + 1), std::max(pi.box.v1, v + 1)};
    }
  out.instances.erase(std::remove_if(out.instances.begin(), out.instances.end(),
                                     [&](const ProjectedInstance& pi) {
                                       return pi.pixels == 0 || pi.pixels < params.min_pixels;
                                     }),
                      out.instances.end());
  return out;
}

double mask_iou(const MaskImage& a, const MaskImage& b) {
  if (!a.same_size(b)) throw std::invalid_argument("mask_iou: masks differ in size");
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    inter += (a.data[i] && b.data[i]);
    uni += (a.data[i] || b.data[i]);
  }
  return uni ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
}

}  // namespace objrecon::fusion
