// Evaluation of a reconstruction folder written by `objrecon run` against a scene with ground
// truth (label.png, object poses, object meshes).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>

#include "objrecon/core/rasterizer.hpp"
#include "objrecon/eval/report.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::eval {

/// Called after each scene frame with (frames done, frames in the scene).
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Ground truth of one frame: every posed model z-buffered together (owner = class id).
[[nodiscard]] RenderResult render_ground_truth(const Frame& frame, const std::vector<const TriangleMesh*>& meshes,
                                               int width, int height);

/// Evaluates every scene frame that has FID.json in `recon_dir` (other frames are counted as
/// frames_without_recon). Meshes are read once per class from
/// FrameSource::models_dir()/<class name>/textured_simple.obj.
///
/// Per GT object (a class of the frame's poses that appears in label.png) and frame:
///  - matching: FID-instances.png vs label.png by mask IoU (match_instances);
///  - Eq. (15): EvalParams::pairs segments between output points of the matched instance that
///    lie within contour_band_px of its mask contour and whose GT owner (z-buffer) is the object;
///  - point-to-surface distance of all its output points to the posed mesh;
///  - coverage of the object's z-buffer pixels by its output pixels.
/// Per object these are pooled over frames; EvalReport::mean averages over objects.
/// EvalReport::segmentation holds the instance-segmentation metrics of the same frames
/// (segmentation.hpp: frame_overlaps of FID-instances.png with the same GT objects, matched at
/// params.match_iou).
///
/// Throws std::invalid_argument for bad params or a scene without ground truth / models, a
/// std::runtime_error when no frame of the scene has a reconstruction, and io::IoError naming
/// the file for unreadable or inconsistent inputs. Never prints.
[[nodiscard]] EvalReport evaluate(const io::SourceOptions& scene, const std::filesystem::path& recon_dir,
                                  const EvalParams& params, const ProgressFn& progress = {});

}  // namespace objrecon::eval
