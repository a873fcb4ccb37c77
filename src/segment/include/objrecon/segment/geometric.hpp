// Model-free instance segmentation of objects on supports (the default segmenter), on a 2x
// downsampled grid: organised cloud -> RANSAC planes, gravity, horizontal supports (floor, desk
// tops, shelves; supports.hpp), walls, and a local table model -> support and wall removal -> watershed regions on a boundary strength (concave creases,
// grazing / flying-pixel cells, colour edges; depth jumps always cut) -> agglomerative merging
// of weak borders, small regions into their neighbours -> support filter (inside the hull of the
// support beneath, standing on it, size; furniture and large planar segments out) -> container insides joined to their outsides -> depth dropouts
// claimed by colour -> hole filling -> full-resolution masks with per-pixel border refinement.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/segment/organized_cloud.hpp"
#include "objrecon/segment/plane.hpp"
#include "objrecon/segment/segmenter.hpp"
#include "objrecon/segment/supports.hpp"

namespace objrecon::segment {

struct GeometricParams {
  CloudParams cloud;  ///< Grid step (default 2 px), depth-jump threshold (0.02 m at 1 m, ~z^2).
  PlaneParams plane;  ///< Support plane RANSAC (fixed seed).
  /// Gravity, horizontal supports (floor, desk tops, shelf boards) and walls. Every support is
  /// a table below; each cell is measured from the support beneath it.
  SupportParams supports;
  /// Cells within table_tol_abs + table_tol_quad * z^2 (metres) of the local table, or below it,
  /// are table. The local table is the plane plus the mean offset of the plane inliers in a
  /// window of table_window x table_window cells (follows a warped board or sensor warp).
  double table_tol_abs = 0.002;
  double table_tol_quad = 0.003;
  int table_window = 15;

  // Boundaries between objects. Each cell gets a boundary strength
  //   B = concave / crease_deg + colour_weight * min(1, colour_gradient / colour_edge),
  // (B = 2 for grazing cells). Regions grow from seeds (B < seed_level) over depth-continuous
  // links in increasing B (a watershed); adjacent regions merge when the mean B along their
  // shared border is below merge_level. Depth jumps always separate. Regions under min_pixels
  // join the neighbour of weakest border.
  /// Concave angle between the normals crease_reach cells either side that counts as a full
  /// crease (degrees). Convex edges (box corners) give no evidence.
  double crease_deg = 50.0;
  int crease_reach = 3;  ///< Grid cells either side of the tested cell.
  /// Cells whose normal is further than this from the viewing ray (degrees) are grazing or
  /// mixed-depth cells: B = 2.
  double veil_deg = 80.0;
  /// Colour gradient (central difference of mean cell RGB in an opponent space whose intensity
  /// axis is scaled by colour_intensity_weight, 0..255 units) that counts as a full colour edge.
  double colour_edge = 30.0;
  double colour_intensity_weight = 0.3;
  /// Weight of colour evidence; below merge_level, colour alone never splits a surface (printed
  /// packaging stays whole), it only tips the balance where a crease is weak.
  double colour_weight = 0.5;
  double seed_level = 0.5;
  double merge_level = 1.3;
  int min_seed_cells = 4;  ///< Smaller seed regions are flooded by their neighbours.
  /// A depth step between neighbouring cells larger than max_depth_step (metres) is a depth
  /// jump at any depth. The z^2 threshold of depth_continuous allows 0.18 m at 3 m, the gap
  /// between an object on a far shelf and the wall behind it; a structured-light sensor's noise
  /// there is ~0.015 m per pixel. Nearer than sqrt(max_depth_step / depth_jump_at_1m) (1.7 m
  /// with the defaults) it changes nothing (infinite: off).
  double max_depth_step = 0.06;

  // Container insides. A component B joins its main neighbour A when A occludes B along their
  // border, B rests on the table (touches it at its own depth) along at most
  // cavity_max_plane_contact of its perimeter, the tops of A and B are level within
  // cavity_rim_tol (metres) and B's top is at least
  // cavity_min_rim_ratio as wide (across the view) as A's: the far rim of a cup or bowl, seen whole
  // while the near rim is foreshortened or partly lost.
  double cavity_max_plane_contact = 0.02;
  double cavity_rim_tol = 0.01;
  double cavity_min_rim_ratio = 1.0;

  /// Cells without depth up to this many cells from valid ones join the neighbour (a component
  /// or the background) of most similar colour, in increasing colour difference: a black cap or
  /// shiny lid joins its object, an infrared shadow on the table stays background.
  int invalid_reach = 12;

  // Support area.
  /// Objects must stand on the plane or on other objects: the lowest point of a component must be
  /// at most this far above the plane (metres).
  double max_base_height = 0.35;
  double max_height = 0.60;  ///< The highest point of a component must be at most this high (m).
  /// At least this fraction of a component's cells must project inside the convex hull of the
  /// plane inliers, enlarged by hull_margin (metres).
  double min_inside_fraction = 0.5;
  double hull_margin = 0.02;
  /// A component floating more than max_base_height over the support beneath most of its cells
  /// may stand on a higher one: the highest support with the component's base within
  /// occluded_base_tol (metres) of it, whose visible hull comes within occluded_support_reach
  /// (metres) of min_inside_fraction of its cells. The object hides the part of the board it
  /// stands on (the back of a desk or shelf), so its cells fell through to a lower support.
  double occluded_support_reach = 0.15;
  double occluded_base_tol = 0.04;
  std::size_t min_pixels = 300;  ///< Smaller components are dropped (full-resolution pixels).
  /// Beyond min_pixels_depth (metres) the pixel threshold falls as 1/z^2, i.e. it becomes a fixed
  /// visible area (min_pixels pixels at that depth), but never below min_pixels_far pixels: an
  /// object 3 m away covers a quarter of the pixels it covers at 1.5 m. With 150 (the default) it
  /// finds most of the far objects of the office rooms; lower, it keeps clutter 3-4 m away in
  /// the TUM frame (README, issue 12). min_pixels_far = min_pixels: a fixed pixel count.
  double min_pixels_depth = 1.5;
  std::size_t min_pixels_far = 150;
  /// The pixel threshold for a component at mean depth z (metres), see min_pixels_depth.
  [[nodiscard]] double min_pixels_at(double z) const;

  // Furniture and background (rooms with several supports). A component is left out when
  /// (spans supports) its top comes within span_tol (metres) of a higher support whose hull holds
  /// at least half of its top cells: a chair column under its seat, a desk leg or panel;
  double span_tol = 0.15;
  double span_margin = 0.05;  ///< Hull margin of that test (metres): an edge just below the top.
  /// (thin and tall) it is taller than thin_min_height (metres) and thin_ratio times taller than
  /// its widest horizontal extent: a chair or table leg;
  double thin_min_height = 0.25;
  double thin_ratio = 6.0;
  /// The floor, for the bar and star tests: with several supports, the lowest one and any patch
  /// less than floor_tol (metres) above it (one floor seen in pieces round the furniture).
  double floor_tol = 0.02;
  /// (a bar) held more than bar_min_lift above its support (or on the floor), lower than
  /// bar_max_height, narrower
  /// than bar_max_width and longer than bar_min_length (metres, principal axes of its
  /// footprint): the spoke of a chair base on its castors;
  double bar_min_lift = 0.025;
  double bar_max_height = 0.15;
  double bar_max_width = 0.08;
  double bar_min_length = 0.12;
  /// (a star) on the floor, lower than star_max_height and longer than star_min_length (metres,
  /// first principal axis of its footprint): a chair's star base, its hub with two or more
  /// spokes (bent, so not a bar). A low floor object must be shorter than star_min_length.
  double star_max_height = 0.20;
  double star_min_length = 0.30;
  /// (large) its visible surface exceeds max_area (m^2): a backrest, a cabinet side;
  double max_area = 0.12;
  /// (sparse) longer than sparse_min_length (metres) across its footprint, with less surface
  /// than sparse_fill times the footprint's length x width: a chair's star base and column;
  double sparse_min_length = 0.3;
  double sparse_fill = 0.8;
  /// (planar) its cells lie on one plane within planar_rms (metres, RMS) and it covers more than
  /// planar_area (m^2) or is longer than planar_length (metres): a board, a panel, a desk edge.
  double planar_rms = 0.005;
  /// The depth noise at mean depth z, planar_rms_quad * z^2 (metres), is taken out of that RMS
  /// (in quadrature) first: a structured-light sensor has sigma_z = sigma_disparity z^2 / (f b),
  /// 0.0017 z^2 per pixel for Kinect v1 / Xtion, half that for the mean of a 2 x 2 cell
  /// (1/metres). 0: the raw RMS.
  double planar_rms_quad = 0.00085;
  double planar_area = 0.06;
  double planar_length = 0.35;
  /// (edge) its top (98 % quantile) is less than min_top (metres) over its support: the
  /// support's own front edge, or a sliver below it (finite; negative: off);
  double min_top = 0.015;
  /// (hidden top) it stands on the floor (a support less than hidden_floor_band metres above the
  /// lowest: objects on a shelf board stand under the board above, their tops hidden by it), most
  /// of its cells lie under a higher support's hull (hull_margin), and in at most
  /// hidden_free_fraction of its image columns is the first valid cell above its top (within
  /// hidden_reach grid cells) farther away beyond a depth jump: a desk leg, a shelf or desk panel,
  /// a chair column, cut off by the chair or the desk in front (image rows: the camera is
  /// assumed roughly upright);
  int hidden_reach = 2;
  double hidden_free_fraction = 0.5;
  double hidden_floor_band = 0.10;
  /// (side cut) it stands on the floor (see floor_tol) and reaches the image's left or right
  /// side: a desk leg, a panel or a chair of which the view holds only a slice (false: off);
  bool floor_side_cut = true;
  /// (a strip) narrower than strip_width (metres, second principal axis) and longer than
  /// planar_length, planar or not: the front edge of a desk top or a shelf board.
  double strip_width = 0.06;

  /// A patch of support cells that a kept component encloses in the image is its own when its
  /// image-plane area at its depth is at least support_hole_min_area (m^2): the floor of a bin or
  /// a tray seen over its rim, not the gap in a mug's handle (infinite: never).
  double support_hole_min_area = 0.002;

  int threads = 1;  ///< Worker threads (>= 1).

  /// Throws std::invalid_argument naming the bad field (also validates cloud and plane).
  void validate() const;
};

/// What segment() found besides the instances, for debugging and tests.
struct GeometricResult {
  std::vector<Instance> instances;  ///< Decreasing score.
  PlaneFit plane;                   ///< The largest RANSAC plane, on the grid of `cloud`.
  Supports supports;                ///< Gravity, supports and walls.
  OrganizedCloud cloud;
  std::vector<std::uint8_t> cell_class;  ///< Per cell: 0 no depth, 1 plane, 2 object.
  std::vector<float> cell_strength;      ///< Per cell: boundary strength B (0 off objects).
  std::vector<int> cell_component;  ///< Per cell: final component id, -1 = none.
};

namespace detail {
struct Workspace;
}

/// The per-frame buffers of GeometricSegmenter (grid, planes, tables, labels), reused by
/// segment_into() from one frame to the next. Opaque; one per calling thread.
class GeometricWorkspace final : public SegmenterWorkspace {
 public:
  GeometricWorkspace();
  ~GeometricWorkspace() override;
  GeometricWorkspace(const GeometricWorkspace&) = delete;
  GeometricWorkspace& operator=(const GeometricWorkspace&) = delete;

 private:
  friend class GeometricSegmenter;
  std::unique_ptr<detail::Workspace> ws_;
};

/// Instances are class_id 0, class_name "object"; score = fraction of the mask with valid depth,
/// damped for masks under 4 * min_pixels. Needs no training data.
class GeometricSegmenter final : public InstanceSegmenter {
 public:
  explicit GeometricSegmenter(GeometricParams params = {});
  [[nodiscard]] std::vector<Instance> segment(const Frame& frame) const override;
  /// A GeometricWorkspace.
  [[nodiscard]] std::unique_ptr<SegmenterWorkspace> make_workspace() const override;
  /// segment() reusing `workspace` (a GeometricWorkspace, or nullptr) and the masks of `out`;
  /// throws std::invalid_argument for another segmenter's workspace.
  void segment_into(const Frame& frame, SegmenterWorkspace* workspace, std::vector<Instance>& out) const override;
  /// segment() with its intermediate results.
  [[nodiscard]] GeometricResult segment_detailed(const Frame& frame) const;
  [[nodiscard]] std::string name() const override { return "geometric"; }
  [[nodiscard]] const GeometricParams& params() const { return params_; }

 private:
  void run(const Frame& frame, detail::Workspace& ws) const;  // Everything before the masks.
  GeometricParams params_;
};

}  // namespace objrecon::segment
