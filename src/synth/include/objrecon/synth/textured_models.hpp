// The textured YCB models (ycbv/models-textured/<class>/textured.obj + .mtl + texture PNG),
// loaded once with what the training layout needs: UV mesh, texture, centre of mass and
// stable resting poses.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/core/mesh.hpp"
#include "objrecon/synth/resting_poses.hpp"
#include "objrecon/synth/scene.hpp"

namespace objrecon::synth {

struct TexturedModel {
  std::string name;  ///< Folder name, e.g. "003_cracker_box".
  int class_id = 0;  ///< 1-based position of `name` in the sorted folder list (YCB-Video ids).
  TriangleMesh mesh;  ///< Object frame, metres, with UVs.
  std::shared_ptr<const ColorImage> texture;
  std::shared_ptr<const TriangleMesh> shadow_mesh;  ///< clustered(mesh, 6 mm), for shadow casting.
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< Centre of mass, object frame.
  std::vector<RestingPose> rests;                 ///< Stable poses, by landing frequency.
  double ir_albedo = 0.5;                         ///< NIR reflectance for the sensor models.
  std::filesystem::path obj_path;                 ///< The OBJ file it was read from.
};

/// Loads every sub-folder of `dir` that holds textured.obj, sorted by name; the texture is the
/// `map_Kd` of textured.mtl (texture_map.png when there is no .mtl or no map_Kd). `threads`
/// (>= 1) models are loaded at once. Throws io::IoError naming the file for a missing folder,
/// a folder without models, an unreadable OBJ / texture, an OBJ without UVs, or a model
/// without a stable resting pose; std::invalid_argument for bad params.
[[nodiscard]] std::vector<TexturedModel> load_textured_models(const std::filesystem::path& dir, int threads = 1,
                                                              const RestingPoseParams& rest = {});

/// `m` as a scene object in its own frame: mesh, class, kind "model", source file, texture,
/// shadow mesh and NIR albedo. The pose and the rest of the material are the caller's.
[[nodiscard]] SceneObject scene_object(const TexturedModel& m);

}  // namespace objrecon::synth
