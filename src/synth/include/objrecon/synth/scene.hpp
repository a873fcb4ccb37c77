// A synthetic tabletop scene: posed meshes with materials, a camera path and a light. Built
// from a seed (scene_layout.cpp) out of the shapes of shapes.hpp or out of YCB models.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/core/mesh.hpp"
#include "objrecon/core/types.hpp"

namespace objrecon::synth {

/// Procedural texture, evaluated at the surface point in the object frame (metres).
enum class Pattern : std::uint8_t {
  Plain,    ///< base colour.
  Bands,    ///< accent where floor(z / period + 0.2713) is odd: hoops, stripes.
  Checker,  ///< accent where the sum of floor(c / period + 0.2713) over x, y, z is odd.
  Label,    ///< accent where label_z0 <= z < label_z1: a printed label band.
  Noise,    ///< base-accent mix by value noise of cells of period and period / 4: carpet, stone.
};

struct Material {
  Rgb8 base{128, 128, 128};
  Rgb8 accent{200, 200, 200};
  Pattern pattern = Pattern::Plain;
  double period_m = 0.02;                ///< Bands / Checker period, metres.
  double label_z0 = 0, label_z1 = 0;     ///< Label band, metres (object z).
  double ir_albedo = 0.5;                ///< Near-infrared reflectance in [0, 1].
  /// UV texture (RGB, looked up bilinearly through the mesh's face_uvs); when set it replaces
  /// the pattern. Shared: the textured models are loaded once.
  std::shared_ptr<const ColorImage> texture;
  double specular = 0;    ///< Blinn-Phong shading only: specular strength, [0, 1].
  double shininess = 32;  ///< Blinn-Phong shading only: exponent of (n . h).
};

/// How render_frame colours the pixels.
enum class Shading : std::uint8_t {
  Lambert,     ///< albedo (ambient + (1 - ambient) max(0, n.l)), flat face normals (tabletop).
  BlinnPhong,  ///< Scene::lighting: coloured light, specular term, smooth normals on UV-textured meshes,
               ///< shadows, exposure, blur, tone curve, noise.
};

/// Light and camera response of the Blinn-Phong shading (all colours linear, 1 = full scale):
/// c = gain * (albedo * (ambient + light max(0, n.l)) + specular light max(0, n.h)^shininess)
/// (direct light times the shadow visibility), blurred by blur_sigma_px, through the tone curve
/// gamma, + N(0, noise_sigma); albedo = the texel or pattern colour / 255.
struct Lighting {
  Eigen::Vector3d light{1, 1, 1};         ///< Directional light colour and strength, per channel.
  Eigen::Vector3d ambient{0.3, 0.3, 0.3};  ///< Ambient light, per channel.
  Eigen::Vector3d gain{1, 1, 1};          ///< Exposure x white balance, per channel.
  double blur_sigma_px = 0;               ///< Gaussian blur of the shaded image (lens, demosaicing), px; 0 = none.
  double gamma = 1;                       ///< Tone curve after the blur: 255 (c / 255)^(1 / gamma), > 0; 1 = none.
  double noise_sigma = 0;                 ///< Per-pixel, per-channel Gaussian noise after the blur, 8-bit levels.
  /// Share of the directional light (diffuse and specular) blocked in the shadow of objects
  /// with casts_shadow, [0, 1]; 0 = no shadows (and no shadow map is rendered).
  double shadow = 0;
  double shadow_softness = 1.5;  ///< Shadow-map filter radius, shadow-map texels (> 0): penumbra width.
  Rgb8 background{38, 40, 46};            ///< Pixels that see no surface.
};

struct SceneObject {
  TriangleMesh mesh;                                              ///< Object frame, metres.
  Eigen::Isometry3d T_world_obj = Eigen::Isometry3d::Identity();  ///< Object -> world.
  /// A moving object: its object -> world pose per frame (one per camera pose); empty = static
  /// at T_world_obj (which is then also its pose of frame 0).
  std::vector<Eigen::Isometry3d> T_world_obj_frames;
  Material material;
  int class_id = 0;        ///< 1-based class id of a labelled object; 0 = table, wall, clutter.
  std::string class_name;  ///< Folder name under models/ (labelled objects only).
  std::string kind;        ///< "box", "bottle", ..., "table", "wall", "clutter", "model".
  bool casts_shadow = true;  ///< Blinn-Phong shading with shadows: whether it shadows others.
  /// Coarse stand-in for `mesh` in the shadow map (object frame); null = `mesh` itself.
  std::shared_ptr<const TriangleMesh> shadow_mesh;
  std::filesystem::path source_model;  ///< The OBJ it was read from (YCB models), else empty.
};

/// World frame: z up, table top on z = 0, the camera looks roughly along +y.
struct Scene {
  /// Labelled objects first, by class id (built-in shapes and models_dir: class_id == index + 1;
  /// textured YCB models: their YCB-Video ids), then the unlabelled ones.
  std::vector<SceneObject> objects;
  std::vector<Eigen::Isometry3d> T_cam_world;  ///< Per frame: world -> colour camera.
  Intrinsics K;                                ///< Colour camera (the registered depth too).
  int width = 640, height = 480;
  Eigen::Vector3d light_world{-0.35, -0.55, 1.0};  ///< Direction towards the light (normalised on use).
  double ambient = 0.3;                            ///< Ambient share of the shading, [0, 1].
  Shading shading = Shading::Lambert;
  Lighting lighting;  ///< Used by Shading::BlinnPhong.
  /// Class names by id (ids without an object: ""); entry 0 is "".
  [[nodiscard]] std::vector<std::string> class_names() const;
  [[nodiscard]] std::size_t labelled() const;  ///< Number of objects with class_id > 0.
};

enum class Motion { Static, Orbit };
[[nodiscard]] Motion parse_motion(const std::string& s);  ///< "static|orbit"; throws.
[[nodiscard]] std::string to_string(Motion m);

/// YCB-Video camera intrinsics (640 x 480).
[[nodiscard]] Intrinsics ycbv_intrinsics();

struct SceneParams {
  int objects = 6;                ///< Labelled objects, 1..50.
  int frames = 10;                ///< Camera poses, >= 1.
  std::uint64_t seed = 1;
  Motion motion = Motion::Static;  ///< Static: one pose. Orbit: an arc around the objects.
  double orbit_arc_deg = 40;      ///< Orbit: azimuth swept over the frames, degrees.
  /// One labelled object slides along the table: the last one placed on the table (not the
  /// stacked pair) moves this far, metres (>= 0; 0 = every object static), at constant speed
  /// from frame slide_start on, away from the other objects, turning by slide_yaw_deg about
  /// its vertical axis over the slide.
  double slide_m = 0;
  int slide_start = 0;            ///< First frame that has moved (>= 0).
  double slide_yaw_deg = 15;      ///< Total turn over the slide, degrees.
  /// Folder of YCB models (<class>/textured_simple.obj, z up); empty = built-in shapes.
  std::filesystem::path models_dir;
  /// Folder of textured YCB models (<class>/textured.obj, ycbv/models-textured): the labelled
  /// objects are `objects` of them chosen by the seed, in their most upright resting pose,
  /// UV-textured (Blinn-Phong shading), with the YCB-Video class ids and names (id = 1-based
  /// position in the sorted folder list). Empty = models_dir or the built-in shapes; not both.
  std::filesystem::path textured_models_dir;
  Intrinsics K = ycbv_intrinsics();
  int width = 640, height = 480;
  /// Throws std::invalid_argument naming the bad value.
  void validate() const;
};

/// Lays out a scene: objects touching each other on a table (the second one stacked on the
/// first, as in the paper's Figure 7), clutter behind them that never occludes them, a wall,
/// and the camera path. Built-in objects: box, box (stacked), bottle, barrel, can, bowl, dark
/// can, white can, then the five kinds in turn; class name NN_kind. YCB mode takes `objects`
/// models chosen by the seed (their own class names); textured YCB mode likewise, with their
/// textures and YCB-Video class ids. Throws std::invalid_argument for bad
/// params and io::IoError for an unreadable models folder.
[[nodiscard]] Scene build_scene(const SceneParams& params);

}  // namespace objrecon::synth
