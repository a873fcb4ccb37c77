// Gravity, supports and furniture rejection on ray-cast rooms with exact geometry: a table top
// at z = 0 over a floor at z = floor_z (both horizontal), boxes for objects and furniture.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment/supports.hpp"
#include "segment/synthetic_scene.hpp"

namespace {

using namespace objrecon;
using namespace objrecon::segment;
using objrecon::testing::render;
using objrecon::testing::SynthBox;
using objrecon::testing::SynthScene;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

/// A table (0.8 m square, top at z = 0) and the floor 0.72 m below, seen from 1.7 m away.
SynthScene room() {
  SynthScene s;
  s.table_half = 0.4;
  s.floor_z = -0.72;
  s.eye = {0.15, -1.7, 0.75};
  s.target = {0.0, -0.35, -0.3};
  s.K = {525.0, 525.0, 319.5, 239.5, 0.0};
  return s;
}

Supports supports_of(const Frame& f, const GeometricParams& p = {}) {
  const OrganizedCloud c = make_organized_cloud(f, p.cloud);
  const PlaneFit primary = fit_support_plane(c, p.plane);
  return find_supports(c, p.plane, p.supports, primary, p.cloud.step / f.intrinsics.fx, f.gravity);
}

TEST(Supports, TwoHorizontalPlanesAtKnownHeightsAreBothFound) {
  const SynthScene s = room();
  const Supports sup = supports_of(render(s));
  ASSERT_TRUE(sup.found);
  ASSERT_EQ(sup.supports.size(), 2u);
  Eigen::Vector3d n;
  double d = 0;
  s.table_plane(n, d);  // up in the camera frame; the table is at up . x = -d
  EXPECT_LT(angle_deg(sup.up, n), 1.0);
  EXPECT_FALSE(sup.from_imu);
  for (const Support& k : sup.supports) EXPECT_LT(angle_deg(k.fit.plane.n, n), 1.5);
  // Increasing height: the floor, then the table 0.72 m above it.
  EXPECT_NEAR(sup.supports[1].height, -d, 0.01);
  EXPECT_NEAR(sup.supports[1].height - sup.supports[0].height, 0.72, 0.015);
  EXPECT_GT(sup.supports[0].area, 0.3);
  EXPECT_TRUE(sup.walls.empty());
}

TEST(Supports, GravityFromTheImuReplacesTheEstimate) {
  const SynthScene s = room();
  Frame f = render(s);
  Eigen::Vector3d n;
  double d = 0;
  s.table_plane(n, d);
  // An IMU reading 3 degrees off the true vertical is taken as is.
  const Eigen::Vector3d g = -(Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * n);
  f.gravity = g;
  const Supports sup = supports_of(f);
  EXPECT_TRUE(sup.from_imu);
  EXPECT_LT(angle_deg(sup.up, -g), 1e-6);
  EXPECT_NEAR(angle_deg(sup.up, n), 3.0, 1e-6);
}

TEST(Supports, EstimateUpPrefersTheParallelFamilyOverOneWall) {
  // A wall of 600 inlier cells facing the camera, a floor (400) and a desk (300) parallel to
  // each other: up is the floor's and desk's normal although the wall is the largest plane.
  PlaneFit wall, floor, desk;
  wall.found = floor.found = desk.found = true;
  wall.plane.n = Eigen::Vector3d(0, 0.3, -1).normalized();
  wall.inlier_count = 600;
  floor.plane.n = Eigen::Vector3d(0, -0.8, -0.6).normalized();
  floor.inlier_count = 400;
  desk.plane.n = Eigen::Vector3d(0.01, -0.8, -0.6).normalized();
  desk.inlier_count = 300;
  const auto up = estimate_up({wall, floor, desk}, SupportParams{});
  ASSERT_TRUE(up.has_value());
  EXPECT_LT(angle_deg(*up, floor.plane.n), 1.0);
  EXPECT_FALSE(estimate_up({}, SupportParams{}).has_value());
}

/// Ids (1-based box index) of the boxes that some instance covers with IoU >= 0.5.
std::vector<int> found_boxes(const SynthScene& s, double* min_iou = nullptr, const GeometricParams& p = {}) {
  std::vector<int> ids;
  const Frame f = render(s, &ids);
  const auto inst = GeometricSegmenter(p).segment(f);
  std::vector<int> found;
  if (min_iou) *min_iou = 1.0;
  for (std::size_t k = 0; k < s.boxes.size(); ++k) {
    double best = 0.0;
    for (const auto& in : inst) best = std::max(best, objrecon::testing::iou(in.mask, ids, static_cast<int>(k) + 1));
    if (best >= 0.5) {
      found.push_back(static_cast<int>(k) + 1);
      if (min_iou) *min_iou = std::min(*min_iou, best);
    }
  }
  return found;
}

TEST(Supports, ObjectsOnTheTableAndTheFloorAreFoundFurnitureIsNot) {
  SynthScene s = room();
  const double fz = s.floor_z;
  s.boxes = {
      {{-0.15, -0.2, 0.0}, {-0.05, -0.1, 0.12}, {200, 60, 50}},          // 1: on the table
      {{0.1, -0.25, 0.0}, {0.18, -0.17, 0.08}, {50, 90, 200}},            // 2: on the table
      {{0.2, -0.75, fz}, {0.4, -0.6, fz + 0.22}, {220, 200, 40}},          // 3: on the floor
      {{-0.45, -0.62, fz}, {-0.41, -0.58, -0.02}, {90, 90, 90}},          // 4: thin tall post
      {{-0.3, -0.95, fz + 0.42}, {0.05, -0.65, fz + 0.47}, {140, 40, 60}},  // 5: chair seat
      {{-0.15, -0.95, fz}, {-0.1, -0.9, fz + 0.42}, {30, 30, 30}},        // 6: its column (front edge)
      {{-0.35, -0.95, fz}, {0.1, -0.9, fz + 0.04}, {30, 30, 30}},         // 7: its base
  };
  double min_iou = 0.0;
  const std::vector<int> found = found_boxes(s, &min_iou);
  EXPECT_EQ(found, (std::vector<int>{1, 2, 3}));
  EXPECT_GT(min_iou, 0.8);
}

TEST(Supports, SingleTableSceneKeepsOneSupport) {
  SynthScene s;  // the tabletop scene of the other segment tests: a table filling the view
  s.boxes = {{{-0.05, -0.05, 0.0}, {0.05, 0.05, 0.1}, {200, 60, 50}}};
  const Supports sup = supports_of(render(s));
  ASSERT_TRUE(sup.found);
  EXPECT_TRUE(sup.supports[sup.reference].primary);
  double min_iou = 0.0;
  EXPECT_EQ(found_boxes(s, &min_iou), (std::vector<int>{1}));
  EXPECT_GT(min_iou, 0.85);
}

TEST(Supports, ObjectHidingTheBackOfItsSupportStandsOnIt) {
  // Seen from steeply above, a flat box (6 cm high, 15 cm deep) across the whole back of a
  // 0.5 m table hides the table behind it, so the table's visible hull ends at the box's front face
  // and most of its top projects outside it (onto the floor's hull, 0.72 m below). It stands on
  // the table: its base is on it and its cells come within occluded_support_reach of its hull.
  SynthScene s = room();
  s.table_half = 0.25;
  s.eye = {0.1, -1.1, 1.6};
  s.target = {0.0, -0.1, -0.3};
  s.boxes = {{{-0.27, 0.1, 0.0}, {0.27, 0.25, 0.06}, {200, 60, 50}}};
  GeometricParams p;
  p.supports.min_support_area = 0.1;  // the box top (0.08 m^2) is not a support of its own
  ASSERT_EQ(supports_of(render(s), p).supports.size(), 2u);
  double min_iou = 0.0;
  EXPECT_EQ(found_boxes(s, &min_iou, p), (std::vector<int>{1}));
  EXPECT_GT(min_iou, 0.8);
  p.occluded_support_reach = 0.0;  // only the visible hull: the box is not held
  EXPECT_TRUE(found_boxes(s, nullptr, p).empty());
}

TEST(Supports, SizeThresholdIsAFixedAreaBeyondMinPixelsDepth) {
  GeometricParams p;
  EXPECT_DOUBLE_EQ(p.min_pixels_at(3.0), 150.0);  // the default: 75 px, held at 150
  p.min_pixels_far = 300;                          // 300 px at any depth
  EXPECT_DOUBLE_EQ(p.min_pixels_at(3.0), 300.0);
  p.min_pixels_far = 100;  // 300 px up to 1.5 m, then a fixed area, at least 100 px
  EXPECT_DOUBLE_EQ(p.min_pixels_at(0.8), 300.0);
  EXPECT_DOUBLE_EQ(p.min_pixels_at(1.5), 300.0);
  EXPECT_DOUBLE_EQ(p.min_pixels_at(2.0), 300.0 * 0.75 * 0.75);  // pixels ~ 1/z^2
  EXPECT_DOUBLE_EQ(p.min_pixels_at(3.0), 100.0);                 // 75 px, held at the floor
  EXPECT_DOUBLE_EQ(p.min_pixels_at(0.0), 300.0);
  p.min_pixels_far = 400;
  EXPECT_THROW(GeometricSegmenter{p}, std::invalid_argument);
  p.min_pixels_far = 100;
  p.occluded_support_reach = -0.1;
  EXPECT_THROW(GeometricSegmenter{p}, std::invalid_argument);
}

TEST(Supports, LegUnderTheTableWithItsTopHiddenIsFurniture) {
  // A leg under the table's front edge, from the floor up to the table, and a board floating in
  // front of it (a chair back) that hides the leg from 0.27 m above the floor up to the table.
  // The visible piece stands on the floor and is neither thin, a bar, nor tall enough to reach
  // the table; but the table's hull holds it and above its top is the nearer board: furniture.
  SynthScene s = room();
  const double fz = s.floor_z;
  s.boxes = {
      {{-0.05, -0.36, fz}, {0.0, -0.31, 0.0}, {90, 90, 90}},     // 1: the leg
      {{-0.2, -0.62, -0.22}, {0.2, -0.58, 0.13}, {140, 40, 60}},  // 2: the board in front
  };
  GeometricParams p;
  EXPECT_TRUE(found_boxes(s, nullptr, p).empty());
  p.hidden_floor_band = 0.0;  // the rule off: the leg piece is an object
  EXPECT_EQ(found_boxes(s, nullptr, p), (std::vector<int>{1}));
  // Without the board the leg reaches the table, and the span test takes it.
  s.boxes.pop_back();
  EXPECT_TRUE(found_boxes(s, nullptr, p).empty());
}

TEST(Supports, StripBelowTheTableTopIsItsEdge) {
  // A 25 cm strip hanging from the table's front edge (3.5 cm high): measured from the floor it
  // floats, so it is measured from the table (hidden-support rule), and its top is not above it.
  SynthScene s = room();
  s.boxes = {{{-0.12, -0.42, -0.035}, {0.13, -0.40, 0.0}, {90, 90, 90}}};
  GeometricParams p;
  EXPECT_TRUE(found_boxes(s, nullptr, p).empty());
  p.min_top = -0.02;  // the rule off
  EXPECT_EQ(found_boxes(s, nullptr, p), (std::vector<int>{1}));
}

TEST(Supports, NoisyBoardIsPlanarOnceTheDepthNoiseIsTakenOut) {
  // A board (0.3 m wide, 2 cm thick, 0.25 m high) standing at the back of the table, under
  // strong depth noise (4 mm at 1 m per pixel, 2 mm for the mean of a 2 x 2 cell): its raw
  // off-plane RMS is above planar_rms, so it passes as an object; less the expected noise
  // (in quadrature) it is a planar board, and is left out.
  SynthScene s = room();
  s.noise_at_1m = 0.004;
  s.boxes = {{{-0.15, 0.2, 0.0}, {0.15, 0.22, 0.25}, {200, 160, 60}}};
  GeometricParams p;
  p.planar_rms_quad = 0.0;
  EXPECT_EQ(found_boxes(s, nullptr, p), (std::vector<int>{1}));
  p.planar_rms_quad = 0.002;
  EXPECT_TRUE(found_boxes(s, nullptr, p).empty());
}

TEST(Supports, LowPieceOnTheFloorLongerThanStarMinLengthIsAStarBase) {
  // Two low boxes on the floor (6 cm high, 12 cm deep): one 0.36 m long, as wide as a chair's
  // hub with two spokes, and one 0.2 m long, an object. Neither is a bar (too deep), sparse
  // (solid) or planar (top and front face). Only the long one is longer than star_min_length.
  SynthScene s = room();
  const double fz = s.floor_z;
  s.boxes = {
      {{-0.4, -0.85, fz}, {-0.04, -0.73, fz + 0.06}, {90, 90, 90}},  // 1: the star base
      {{0.15, -0.85, fz}, {0.35, -0.73, fz + 0.06}, {200, 60, 50}},  // 2: the object
  };
  GeometricParams p;
  double min_iou = 0.0;
  EXPECT_EQ(found_boxes(s, &min_iou, p), (std::vector<int>{2}));
  EXPECT_GT(min_iou, 0.8);
  p.star_min_length = 0.5;  // the long box is short enough now
  EXPECT_EQ(found_boxes(s, nullptr, p), (std::vector<int>{1, 2}));
  p.star_min_length = 0.3;
  p.star_max_height = 0.05;  // lower than the boxes' tops: the rule takes neither
  EXPECT_EQ(found_boxes(s, nullptr, p), (std::vector<int>{1, 2}));
}

TEST(Supports, TrayFloorSeenOverItsRimIsPartOfTheTray) {
  // An open tray on the floor, seen from above: four walls (3 cm thick, 6 cm high) round a 1 cm
  // base plate. The plate's top is support-level (plane cells), enclosed in the image by the
  // walls; without the rule the mask is the walls only.
  SynthScene s = room();
  const double fz = s.floor_z;
  s.eye = {0.11, -1.5, 1.2};
  s.target = {0.11, -0.79, fz};
  const Rgb8 c{60, 160, 70};
  s.boxes = {
      {{0.0, -0.9, fz}, {0.22, -0.68, fz + 0.01}, c},  // 1: the base plate
      {{0.0, -0.9, fz}, {0.22, -0.87, fz + 0.06}, c},  // 2: near wall
      {{0.0, -0.71, fz}, {0.22, -0.68, fz + 0.06}, c},  // 3: far wall
      {{0.0, -0.9, fz}, {0.03, -0.68, fz + 0.06}, c},  // 4: left wall
      {{0.19, -0.9, fz}, {0.22, -0.68, fz + 0.06}, c},  // 5: right wall
  };
  std::vector<int> ids;
  const Frame f = render(s, &ids);
  std::size_t plate = 0;
  for (int& x : ids) {
    plate += x == 1;
    x = x >= 1 ? 1 : -1;  // the tray: all five boxes
  }
  ASSERT_GT(plate, 300u);  // the plate is seen over the near wall
  auto tray_iou = [&](const GeometricParams& p) {
    double best = 0.0;
    for (const auto& in : GeometricSegmenter(p).segment(f)) best = std::max(best, objrecon::testing::iou(in.mask, ids, 1));
    return best;
  };
  GeometricParams p;
  const double with = tray_iou(p);
  p.support_hole_min_area = std::numeric_limits<double>::infinity();  // the rule off
  const double without = tray_iou(p);
  EXPECT_GT(with, 0.8);
  EXPECT_GT(with, without + 0.1);
}

TEST(Supports, FarObjectIsCutFromThePostBehindItByMaxDepthStep) {
  // room()'s table seen from 2.8 m: a box on it and a post 0.14 m behind it. Their inverse depths
  // differ by ~0.017 1/m, under the 0.02 1/m jump, but the step is above max_depth_step: with
  // the rule the box's mask holds none of the post; without it, a band of the post's cells.
  SynthScene s = room();
  s.eye = {0.24, -2.51, 1.38};
  s.boxes = {
      {{-0.15, -0.2, 0.0}, {-0.05, -0.1, 0.12}, {200, 60, 50}},  // 1: the object
      {{-0.14, 0.03, 0.0}, {-0.06, 0.05, 0.14}, {190, 70, 60}},  // 2: a post behind it
  };
  std::vector<int> ids;
  const Frame f = render(s, &ids);
  // IoU of the box's best instance with the box, and that instance's IoU with the post.
  auto box = [&](const GeometricParams& p) {
    std::pair<double, double> best{0.0, 0.0};
    for (const auto& in : GeometricSegmenter(p).segment(f)) {
      const double a = objrecon::testing::iou(in.mask, ids, 1);
      if (a > best.first) best = {a, objrecon::testing::iou(in.mask, ids, 2)};
    }
    return best;
  };
  GeometricParams p;
  const auto with = box(p);
  p.max_depth_step = std::numeric_limits<double>::infinity();  // the rule off
  const auto without = box(p);
  EXPECT_GT(with.first, 0.84);
  EXPECT_LT(with.second, 0.005);
  EXPECT_GT(without.second, 0.01);
  EXPECT_GT(with.first, without.first);
}

TEST(Supports, FloorPieceCutByTheImageSideIsFurniture) {
  SynthScene s = room();
  const double fz = s.floor_z;
  s.boxes = {
      {{0.2, -0.75, fz}, {0.4, -0.6, fz + 0.22}, {220, 200, 40}},    // 1: on the floor, whole in view
      {{-1.1, -0.8, fz}, {-0.85, -0.65, fz + 0.22}, {200, 60, 50}},  // 2: on the floor, cut by the left side
  };
  std::vector<int> ids;
  const Frame f = render(s, &ids);
  bool cut = false;
  for (int v = 0; v < s.height; ++v) cut = cut || ids[static_cast<std::size_t>(v * s.width)] == 2;
  ASSERT_TRUE(cut);  // box 2 reaches the image's left column
  EXPECT_EQ(found_boxes(s), (std::vector<int>{1}));
  GeometricParams p;
  p.floor_side_cut = false;  // the rule off: both found
  EXPECT_EQ(found_boxes(s, nullptr, p), (std::vector<int>{1, 2}));
}

TEST(Supports, ParamsAreValidated) {
  SupportParams p;
  EXPECT_NO_THROW(p.validate());
  p.min_support_area = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  GeometricParams g;
  g.thin_ratio = 0.5;
  EXPECT_THROW(GeometricSegmenter{g}, std::invalid_argument);
  for (auto bad : {+[](GeometricParams& q) { q.hidden_reach = 0; }, +[](GeometricParams& q) { q.hidden_free_fraction = 1.5; },
                   +[](GeometricParams& q) { q.hidden_floor_band = -0.1; }, +[](GeometricParams& q) { q.planar_rms_quad = -1e-3; },
                   +[](GeometricParams& q) { q.min_top = std::nan(""); }, +[](GeometricParams& q) { q.floor_tol = -0.01; },
                   +[](GeometricParams& q) { q.star_min_length = 0.0; }, +[](GeometricParams& q) { q.star_max_height = -0.1; },
                   +[](GeometricParams& q) { q.support_hole_min_area = std::nan(""); },
                   +[](GeometricParams& q) { q.max_depth_step = 0.0; }}) {
    GeometricParams q;
    bad(q);
    EXPECT_THROW(GeometricSegmenter{q}, std::invalid_argument);
  }
}

}  // namespace
