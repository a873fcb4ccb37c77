// Structured-light depth (PrimeSense: Kinect v1, Asus Xtion; the YCB-Video sensor), registered
// to the colour camera. Sources of the parameters:
//  - Khoshelham & Elberink 2012, "Accuracy and resolution of Kinect depth data for indoor
//    mapping applications" (Sensors 12(2)): depth is triangulated from disparity, so the random
//    error is sigma_z = z^2 / (f b) * sigma_d, growing with z^2 to about 4 cm at 5 m; depth
//    resolution is set by the disparity quantisation (1/8 pixel).
//  - Nguyen, Izadi & Lovell 2012, "Modeling Kinect sensor noise for improved 3D reconstruction
//    and tracking" (3DIMPVT): axial sigma 0.0012 + 0.0019 (z - 0.4)^2 m (about 1.9 mm at 1 m),
//    lateral noise about 0.8 px at edges.
// The projector sits a baseline beside the IR camera: surfaces it cannot light (beside the
// edges of nearer objects) have no depth, the "shadow bands" of structured light.
#pragma once

#include <vector>

#include "objrecon/core/rasterizer.hpp"
#include "objrecon/synth/rng.hpp"

namespace objrecon::synth {

struct StructuredLightParams {
  double ir_focal_px = 580;         ///< IR camera focal length (640x480), px: disparity unit.
  double baseline_m = 0.075;        ///< Projector - IR camera baseline, m (Kinect v1 / Xtion).
  /// Disparity noise before quantisation, IR px. With the 1/8 px quantisation this gives
  /// sigma_z = 1.9 mm at 1 m and 7.7 mm at 2 m (Nguyen et al.: 1.9 mm, 6.1 mm).
  double disparity_sigma_px = 0.075;
  double disparity_step_px = 0.125;  ///< Disparity quantisation, IR px (1/8 px sub-pixel).
  double lateral_sigma_px = 0.8;    ///< Lateral noise at depth edges, IR px (Nguyen et al.).
  double edge_jump_m = 0.02;        ///< Neighbour depth difference that makes an edge, m.
  double max_incidence_deg = 78;    ///< No depth beyond this angle to the surface normal, deg.
  double min_ir_albedo = 0.04;      ///< No depth on surfaces darker than this in the NIR.
  double dropout = 0.002;           ///< Share of pixels randomly without depth.
  double min_depth_m = 0.5, max_depth_m = 3.5;  ///< Working range, m.
  void validate() const;            ///< Throws std::invalid_argument.
  /// sigma_z at depth z for a surface facing the camera: z^2 / (f b) sqrt(sd^2 + step^2 / 12).
  [[nodiscard]] double expected_sigma_m(double z) const;
};

/// Simulates the sensor's depth for what the colour camera sees: `view` is a render through
/// `K`, ir_albedo[id] the NIR reflectance of render id (missing ids: 1). Pixels without depth
/// are 0. Throws std::invalid_argument on inconsistent inputs.
[[nodiscard]] DepthImage simulate_structured_light(const RenderResult& view, const Intrinsics& K,
                                                   const std::vector<double>& ir_albedo,
                                                   const StructuredLightParams& params, Rng& rng);

/// The projector's shadow (1 = the projector cannot light the pixel's surface), projector at
/// +baseline_m along the camera's x axis. With a baseline along x the epipolar lines are the
/// image rows, and a surface point is unlit when a point to its right on the row projects
/// into the projector at a column left of its own (u - fx b / z), plus 0.25 px: one scan per row.
[[nodiscard]] MaskImage projector_shadow(const DepthImage& depth, const Intrinsics& K,
                                         const StructuredLightParams& params);

}  // namespace objrecon::synth
