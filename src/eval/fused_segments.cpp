#include "objrecon/eval/fused_segments.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "objrecon/core/camera.hpp"
#include "objrecon/eval/distance_transform.hpp"

namespace objrecon::eval {

std::vector<ObjectPoint> visible_model_points(const std::vector<OrientedPoint>& model, const Eigen::Isometry3d& T_cam_world,
                                              const Intrinsics& K, int width, int height, int splat_px, double depth_slack,
                                              double max_grazing_deg) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535)
    throw std::invalid_argument("visible_model_points: image size must be 1..65535 on each side");
  if (splat_px < 0 || !(depth_slack >= 0)) throw std::invalid_argument("visible_model_points: bad splat or slack");
  struct Proj {
    Eigen::Vector3d pc;  // moved along its tangent plane onto the ray of its pixel's centre
    int u, v;
  };
  std::vector<Proj> proj;
  proj.reserve(model.size());
  const double min_cos = std::cos((90.0 - max_grazing_deg) * M_PI / 180.0);
  Image<float> zbuf(width, height, std::numeric_limits<float>::infinity());
  for (const auto& m : model) {
    const Eigen::Vector3d pc = T_cam_world * m.p;
    // Behind the camera, facing away, or seen within max_grazing_deg of edge-on (where a
    // sub-pixel shift moves the ground-truth depth of its pixel by centimetres).
    if (pc.z() <= 1e-3 || (T_cam_world.linear() * m.n).dot(pc) > -min_cos * pc.norm() * m.n.norm()) continue;
    const Eigen::Vector2d uv = project(K, pc);
    const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
    if (!zbuf.inside(u, v)) continue;
    // Surfel splat: each pixel of the footprint takes the depth where its ray meets the
    // point's tangent plane, so that a steep surface (an object's rim) does not hide itself.
    const Eigen::Vector3d nc = T_cam_world.linear() * m.n;
    for (int dv = -splat_px; dv <= splat_px; ++dv)
      for (int du = -splat_px; du <= splat_px; ++du) {
        if (!zbuf.inside(u + du, v + dv)) continue;
        const double den = nc.dot(pixel_ray(K, u + du, v + dv));
        if (den >= 0) continue;  // the plane is seen edge-on or from behind there
        const double t = nc.dot(pc) / den;
        if (!(t > 0) || std::abs(t - pc.z()) > 0.05) continue;
        float& z = zbuf.at(u + du, v + dv);
        z = std::min(z, static_cast<float>(t));
      }
    // The point's tangent plane where the ray of its pixel's centre meets it: the model's
    // surface at that pixel, as the per-frame points are (lateral sub-pixel offsets would
    // otherwise enter Eq. (15) as length errors).
    const Eigen::Vector3d ray = pixel_ray(K, u, v);
    const double den = nc.dot(ray);
    if (den >= 0) continue;
    proj.push_back({ray * (nc.dot(pc) / den), u, v});
  }
  std::vector<ObjectPoint> out;
  for (const auto& q : proj) {
    if (q.pc.z() > static_cast<double>(zbuf.at(q.u, q.v)) + depth_slack) continue;  // hidden by the model
    ObjectPoint p;
    p.p = q.pc.cast<float>();
    p.u = static_cast<std::uint16_t>(q.u);
    p.v = static_cast<std::uint16_t>(q.v);
    out.push_back(p);
  }
  return out;
}

// Eq. (15)-(16) on the fused model's points.
SegmentErrors fused_segment_errors(const std::vector<OrientedPoint>& model, const Eigen::Isometry3d& T_cam_world,
                                   const Intrinsics& K, const DepthImage& gt_depth, const LabelImage& gt_owner,
                                   std::uint16_t class_id, const EvalParams& params, std::uint64_t seed) {
  if (!gt_depth.same_size(gt_owner)) throw std::invalid_argument("fused_segment_errors: GT depth and owner differ in size");
  std::vector<ObjectPoint> pts = visible_model_points(model, T_cam_world, K, gt_owner.width, gt_owner.height);
  for (auto& p : pts) p.class_id = class_id;
  MaskImage mask(gt_owner.width, gt_owner.height, 0);
  for (std::size_t i = 0; i < mask.size(); ++i) mask.data[i] = gt_owner.data[i] == class_id;
  return segment_length_errors(pts, contour_band(mask, params.contour_band_px), gt_depth, gt_owner, class_id, K, params,
                               seed);
}

}  // namespace objrecon::eval
