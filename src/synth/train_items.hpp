// Internal: objects being placed by the ycb-train and office layouts: textured models in
// resting poses, distractor shapes, touching and stacked placement on a support, furniture.
#pragma once

#include <vector>

#include "objrecon/synth/rng.hpp"
#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/textured_models.hpp"
#include "placement.hpp"

namespace objrecon::synth::detail {

/// An object being placed: the scene object, its footprint, and its rested shape.
struct Item {
  SceneObject obj;
  Footprint fp;
  Eigen::Matrix3d R_rest = Eigen::Matrix3d::Identity();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< Rested-frame point put at (centre, z).
  double height = 0;
  double z = 0;                                  ///< Height of its base above the table.
  std::vector<Eigen::Vector2d> top, support;      ///< Flat top and contact polygons, relative to offset.
  Eigen::Vector2d com = Eigen::Vector2d::Zero();  ///< Centre of mass (x, y), relative to offset.
};

/// Object -> world of `it` standing at (fp.centre, z) turned by fp.yaw.
[[nodiscard]] Eigen::Isometry3d pose_of(const Item& it);
/// Model `m` in its upright resting pose (chance upright_share) or one drawn at random.
[[nodiscard]] Item model_item(const TexturedModel& m, double upright_share, Rng& rng);
/// A built-in shape of random size and material, label 0.
[[nodiscard]] Item distractor_item(Rng& rng);
/// Whether `f` overlaps none of `others` (grown by gap).
[[nodiscard]] bool free_of(const Footprint& f, const std::vector<Footprint>& others, double gap);
/// Places `it` on the table touching (within a small random gap) a random placed footprint.
void place_on_table(Item& it, const std::vector<Footprint>& placed, Rng& rng);
/// Puts `it` on the flat top of `base` (centre of mass and contact polygon inside it, 3 mm in).
[[nodiscard]] bool place_on_top(Item& it, const Item& base, const std::vector<Footprint>& others, Rng& rng);
/// An unlabelled object casting no shadow.
[[nodiscard]] SceneObject furniture(const char* kind, TriangleMesh mesh, const Eigen::Isometry3d& T, const Material& m);

}  // namespace objrecon::synth::detail
