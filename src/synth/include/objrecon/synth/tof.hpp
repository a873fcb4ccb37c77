// Time-of-flight depth (Microsoft Kinect v2): a 512x424 depth camera beside the colour camera,
// its depth registered to the colour image. Sources of the parameters:
//  - Fankhauser et al. 2015, "Kinect v2 for mobile robot navigation: evaluation and modeling"
//    (ICAR): axial noise sigma_z(z, theta) = 1.5 - 0.5 z + 0.3 z^2 + 0.1 z^1.5 theta^2 /
//    (pi/2 - theta)^2 mm (z in m, theta the incidence angle), i.e. 1.3 mm at 1 m and 1.7 mm at
//    2 m facing the camera; the noise grows towards the image border; range 0.5-4.5 m.
//  - Sarbolandi, Lefloch & Kolb 2015, "Kinect range sensing: structured-light versus
//    time-of-flight Kinect" (CVIU): ToF error sources - flying (mixed) pixels at depth
//    discontinuities, multi-path interference that lengthens depth in concave corners,
//    intensity-related error and dropouts on dark surfaces and at grazing angles.
//  - Depth intrinsics: typical factory values of a Kinect v2 (fx = fy = 365.456,
//    cx = 254.878, cy = 205.395); the depth image holds z in whole millimetres.
// Magnitudes the sources do not pin down (border gain, flying-pixel share, multipath gain,
// amplitude threshold) are our choices and are named as such below.
#pragma once

#include <vector>

#include "objrecon/core/rasterizer.hpp"
#include "objrecon/synth/rng.hpp"

namespace objrecon::synth {

struct TofParams {
  int width = 512, height = 424;  ///< Depth camera resolution, px.
  Intrinsics K = {365.456, 365.456, 254.878, 205.395, 0};
  /// Centre of the depth camera in the colour camera frame (axes parallel), m. The Kinect v2
  /// has its colour camera about 5 cm beside the depth camera.
  Eigen::Vector3d position_m{0.052, 0, 0};
  /// Fankhauser et al. axial noise, mm: a0 + a1 z + a2 z^2 + a3 z^1.5 theta^2 / (pi/2 - theta)^2.
  double a0_mm = 1.5, a1_mm = -0.5, a2_mm = 0.3, a3_mm = 0.1;
  double max_noise_theta_deg = 80;  ///< theta is clamped here in the noise model, deg.
  /// sigma *= 1 + border_gain * rho^2, rho = normalised distance from the image centre (1 in
  /// the corners). Our choice: noise doubles in the corners.
  double border_gain = 1.0;
  double edge_jump_m = 0.02;   ///< Neighbour depth difference that makes a discontinuity, m.
  /// Share of discontinuity pixels (both sides) that become flying pixels; our choice (the
  /// driver's edge filter removes part of them).
  double flying_share = 0.5;
  double flying_mix_min = 0.1;  ///< A flying pixel reports a z + (1 - a) z_nb, a in [min, 1 - min].
  /// Multipath: z += multipath_gain_m * C, C in [0, 1] the concavity around the pixel: the mean
  /// over a ring of neighbours q of cos(p) cos(q), the cosines between the normals and the line
  /// p-q where both surfaces face each other (0 on planes and convex shapes, about 0.1-0.25 in
  /// a right-angled corner). The gain is our choice.
  double multipath_gain_m = 0.015;
  int multipath_radius_px = 6;  ///< Neighbour ring radius of C (and half of it), px.
  double grazing_start_deg = 70, grazing_end_deg = 85;  ///< Hole probability 0 -> 1, deg.
  /// Holes where albedo cos(theta) / r^2 (r in m) is below this: dark and far surfaces.
  double min_amplitude = 0.02;
  double dropout = 0.001;      ///< Share of pixels randomly without depth.
  double quantum_m = 0.001;    ///< Depth quantisation (millimetre depth images), m.
  double min_depth_m = 0.5, max_depth_m = 4.5;  ///< Working range, m.
  double footprint_scale = 1.15;  ///< Registration: splat size / projected pixel size.
  void validate() const;          ///< Throws std::invalid_argument.
  /// Axial sigma (m) at depth z (m), incidence theta (rad), normalised radius rho.
  [[nodiscard]] double axial_sigma_m(double z, double theta, double rho) const;
};

struct TofResult {
  DepthImage tof;      ///< On the depth camera grid, metres, 0 = no depth.
  MaskImage flying;    ///< Depth camera grid: 1 = flying pixel.
  DepthImage registered;  ///< On the colour grid (see register_tof).
};

/// Renders `objects` (colour camera frame) from the depth camera and applies the model:
/// range, amplitude and grazing holes, dropout, flying pixels, multipath, axial noise, 1 mm
/// quantisation; then registers onto a width x height colour image through K. ir_albedo[id]
/// is the NIR reflectance of object id (missing ids: 0.5). Only the window of the depth image
/// that can reach the colour image is rendered and simulated.
[[nodiscard]] TofResult simulate_tof(const std::vector<RenderObject>& objects, const std::vector<double>& ir_albedo,
                                     const Intrinsics& K, int width, int height, const TofParams& params, Rng& rng);

/// The model applied to a render taken from the depth camera (depth-camera frame) that covers
/// the depth pixels [u0, u0 + view width) x [v0, v0 + view height); the result is full size
/// (width x height of params), 0 outside that window. `registered` is left empty.
[[nodiscard]] TofResult apply_tof_model(const RenderResult& tof_view, const std::vector<double>& ir_albedo,
                                        const TofParams& params, Rng& rng, int u0 = 0, int v0 = 0);

/// Registration to colour: every depth sample is back-projected, moved into the colour frame
/// and splatted over the projection of its pixel footprint (footprint_scale times the
/// projected pixel, first-order in the sample's depth gradient) with a z-buffer. Colour
/// pixels that no footprint covers (parallax occlusions, invalid samples) stay 0.
[[nodiscard]] DepthImage register_tof(const DepthImage& tof, const TofParams& params, const Intrinsics& K,
                                      int width, int height);

}  // namespace objrecon::synth
