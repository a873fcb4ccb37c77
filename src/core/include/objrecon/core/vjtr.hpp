// VJTR, geometric form: depth recovery, depth optimisation and depth fusion (Sec. 2.3,
// Eq. (1)-(9)) that turn one instance's pixels into metric, coloured 3D points.
//
// The paper learns K of Eq. (8)-(9) with a ResNet-152 per point; here W = M^{-1} I of
// Eq. (5)-(6) is evaluated with the camera model, and the learned correction is replaced by
// an explicit model of what it corrects: missing depth (recovery) and depth that does not
// belong to the object's own surface (mixed/flying pixels, background or occluder bleeding
// across the mask contour), which is detected by its consistency with the object's surface
// fitted from the inside of the mask, never with a window that straddles the edge.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/core/depth_estimate.hpp"
#include "objrecon/core/types.hpp"

namespace objrecon {

enum class PointSelection {
  Stride,   ///< k = w / stride pixels on a uniform lattice over the mask (paper: k = w/5).
  Contour,  ///< The mask's contour pixels (the paper's Figure 5c).
  All,      ///< Every mask pixel.
};
[[nodiscard]] PointSelection parse_point_selection(const std::string& s);  ///< throws
[[nodiscard]] std::string to_string(PointSelection s);

enum class DepthMode {
  Raw,      ///< Raw depth; invalid pixels are dropped. The baseline.
  Recover,  ///< Depth recovery only: holes filled by the 5x5 mask-restricted mean (paper).
  Surface,  ///< Recovery and optimisation against the object's own surface (default).
  /// Learned VJTR (Eq. (8)-(9), K learned): depth and confidence from a DepthEstimate; raw
  /// depth is kept where it agrees with the estimate, replaced where not, and points of low
  /// confidence are dropped.
  Learned,
  /// Learned and Surface combined (VjtrParams::hybrid_primary says which comes first): a point
  /// takes the primary estimate where that resolves it (learned: confidence >= min_confidence;
  /// surface: recovered or optimised), else the other one; dropped only when both fail.
  Hybrid,
};
[[nodiscard]] DepthMode parse_depth_mode(const std::string& s);  ///< "raw|recover|surface|learned|hybrid"
[[nodiscard]] std::string to_string(DepthMode m);
/// Whether the mode needs a DepthEstimate (Learned, Hybrid).
[[nodiscard]] constexpr bool uses_estimate(DepthMode m) { return m == DepthMode::Learned || m == DepthMode::Hybrid; }

/// Hybrid mode: the estimate a point takes first.
enum class HybridPrimary {
  Learned,  ///< The network where confident; the surface repairs the unsure points.
  Surface,  ///< The geometric surface mode; the network (where confident) takes the points it drops.
};
[[nodiscard]] HybridPrimary parse_hybrid_primary(const std::string& s);  ///< "learned|surface"
[[nodiscard]] std::string to_string(HybridPrimary h);

struct VjtrParams {
  PointSelection selection = PointSelection::Stride;
  int stride = 5;                  ///< Stride selection: k = w / stride. >= 1.
  DepthMode depth = DepthMode::Surface;
  int recovery_radius = 2;         ///< Recover mode: (2r+1)^2 mean window, px (paper: 5x5).
  /// Surface mode: pixels closer than this to the mask contour are checked against the
  /// surface extrapolated from further inside, px.
  int band_px = 5;
  int support_radius = 3;          ///< Surface fit window half-size, px.
  /// Pixels further than this from the accepted surface are dropped rather than filled, px.
  int max_fill_radius = 12;
  /// Neighbouring pixels belong to one surface when their depths differ by less than
  /// jump_abs_m + jump_coeff * z^2 (metres; z in metres).
  double jump_abs_m = 0.010;
  double jump_coeff = 0.006;
  /// Besides the largest jump-free surface of the mask, surfaces of at least this fraction of
  /// its size are the object's too (concave objects); smaller ones bled in. Dimensionless.
  double min_part_fraction = 0.25;
  /// Surfaces smaller than this are speckle, px.
  std::size_t min_surface_px = 30;
  std::size_t min_support = 6;     ///< Pixels needed for a surface fit.
  /// Points this close to the contour are dropped (0 = none), px. Their depth mixes the
  /// object and what lies behind it; the lattice points just inside still cover the edge.
  int drop_within_px = 1;
  /// Points this close to the contour whose depth was filled, not measured, are dropped, px.
  int drop_filled_within_px = 0;
  /// Points within band_px of the contour on a surface tilted more than this from facing
  /// the camera are dropped: there the sensor's depth is unreliable (90 = keep all), degrees.
  double max_tilt_deg = 60.0;
  /// ... but only where the depth there is noisier than this many sigma(z): exact depth on a
  /// steep surface is kept. Dimensionless, >= 0.
  double grazing_rms_factor = 1.0;
  /// Fit a quadratic (not a plane) in inverse depth where the support allows it.
  /// Measured on YCB-Video 0001: quadrics extrapolate noise and do worse than planes.
  bool quadratic = false;
  /// Depth residual accepted against the fitted surface: tol_abs_m + tol_sigma * sigma(z)
  /// with sigma(z) = noise_coeff * z^2 (structured light / ToF axial noise model, metres).
  double tol_abs_m = 0.004;
  double tol_sigma = 3.0;
  double noise_coeff = 0.0015;     ///< 1/m; sigma = 1.5 mm at 1 m.
  /// Learned mode: points whose estimated confidence is lower are dropped (counted in
  /// VjtrResult::low_confidence); hybrid mode repairs them from the surface. In [0, 1].
  double min_confidence = 0.5;
  /// Hybrid mode: which of learned and surface comes first (see HybridPrimary).
  HybridPrimary hybrid_primary = HybridPrimary::Learned;
  double min_depth_m = 0.1;        ///< Depth outside [min, max] counts as invalid, metres.
  double max_depth_m = 10.0;
  void validate() const;           ///< Throws std::invalid_argument.
};

/// How each selected point's depth was obtained.
enum class DepthSource : std::uint8_t { Raw = 0, Recovered = 1, Repaired = 2 };

struct VjtrResult {
  std::vector<ObjectPoint> points;      ///< Depth fusion output W, one per kept selection.
  std::vector<DepthSource> source;      ///< Parallel to points.
  std::size_t w = 0;                    ///< Mask pixels.
  std::size_t k = 0;                    ///< Selected pixels (2DM).
  std::size_t recovered = 0;            ///< Invalid raw depth filled.
  std::size_t repaired = 0;             ///< Raw depth replaced by the surface estimate.
  std::size_t unresolved = 0;           ///< Selected but dropped: no depth and no support.
  std::size_t edge_dropped = 0;         ///< Dropped on the contour ring or a grazing surface.
  /// Learned: dropped for low confidence. Hybrid: dropped because neither estimate resolved
  /// them (low confidence, no surface).
  std::size_t low_confidence = 0;
  /// Hybrid mode: points whose depth came from the surface (learned first: the low-confidence
  /// ones the surface repaired; surface first: every point the surface resolved). They may
  /// still be dropped by the edge rules like any other point.
  std::size_t surface_fallback = 0;
};

/// Lattice offset a for stride selection: pixels with (u + a v) mod stride == 0 form a lattice
/// of density 1/stride whose nearest neighbours are as far apart as possible.
[[nodiscard]] int stride_lattice_offset(int stride);

/// The pixels VJTR reconstructs for a mask (the paper's 2DM), row-major order.
[[nodiscard]] std::vector<std::uint32_t> select_points(const MaskImage& mask, const BBox& box,
                                                       PointSelection selection, int stride);
/// select_points into `out` (cleared first; its capacity reused).
void select_points_into(const MaskImage& mask, const BBox& box, PointSelection selection, int stride,
                        std::vector<std::uint32_t>& out);

/// Runs VJTR on one instance. Preconditions: frame colour, depth and mask have one size, the
/// intrinsics are valid, and instance.box, unless empty, contains the whole mask. Points carry (u, v), `instance_id` and the instance's class.
/// Learned and hybrid modes need `estimate` (throws std::invalid_argument without one); an
/// empty estimate leaves every point unresolved (learned) or to the surface (hybrid). Other
/// modes ignore it.
[[nodiscard]] VjtrResult vjtr(const Frame& frame, const Instance& instance,
                              std::uint16_t instance_id, const VjtrParams& params,
                              const DepthEstimate* estimate = nullptr);

/// What vjtr reuses from call to call (the crop's buffers, the selection), so that instances of
/// similar size allocate nothing once the first is done. One per thread at a time.
class VjtrWorkspace {
 public:
  VjtrWorkspace();
  ~VjtrWorkspace();
  VjtrWorkspace(VjtrWorkspace&&) noexcept;
  VjtrWorkspace& operator=(VjtrWorkspace&&) noexcept;
  struct Impl;
  [[nodiscard]] Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// vjtr into `out` (its point buffers reused) with `workspace`; the same result.
void vjtr(const Frame& frame, const Instance& instance, std::uint16_t instance_id, const VjtrParams& params,
          const DepthEstimate* estimate, VjtrWorkspace& workspace, VjtrResult& out);

}  // namespace objrecon
