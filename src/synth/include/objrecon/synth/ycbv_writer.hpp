// Writing a synthetic recording in the YCB-Video layout, so that io::open_source reads it:
//   DIR/NNNNNN-color.png      8-bit RGB
//   DIR/NNNNNN-depth.png      16-bit, metres * factor_depth (10000)
//   DIR/NNNNNN-depth-gt.png   the same, noise-free
//   DIR/NNNNNN-label.png      8-bit class id per pixel
//   DIR/NNNNNN-meta.mat       MATLAB v5: intrinsic_matrix, factor_depth, cls_indexes, poses,
//                             center, rotation_translation_matrix
//   DIR/models/<class>/textured_simple.obj   (class id i = i-th sorted folder name)
// Every file is written atomically (temporary file in the same folder, then rename) and holds
// no time stamp, so the same input gives the same bytes.
#pragma once

#include <filesystem>
#include <string>

#include "objrecon/core/mesh.hpp"
#include "objrecon/synth/frame.hpp"

namespace objrecon::synth {

inline constexpr double kFactorDepth = 10000.0;  ///< YCB-Video depth PNG units per metre.

/// Writes NNNNNN-meta.mat with libmatio's write API. Throws io::IoError naming the file.
void write_ycbv_meta(const std::filesystem::path& path, const Intrinsics& K, double factor_depth,
                     const std::vector<ObjectPose>& poses, const Eigen::Isometry3d& T_cam_world);

/// Writes an 8-bit grey PNG of class ids; throws io::IoError for an id above 255.
void write_label_png8(const std::filesystem::path& path, const LabelImage& labels);

/// Writes `mesh` as OBJ text (`v` and `f` lines, shortest round-trip floats), atomically.
void write_obj(const std::filesystem::path& path, const TriangleMesh& mesh, const std::string& comment);

/// Writes the five files of one frame into `dir` with stem `id` (e.g. "000000").
void write_frame(const std::filesystem::path& dir, const std::string& id, const SynthFrame& frame);

}  // namespace objrecon::synth
