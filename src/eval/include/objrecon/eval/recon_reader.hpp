// Reading the per-frame outputs of `objrecon run`: FID.ply, FID-instances.png and FID.json.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::eval {

/// One entry of FID.json "instances". Numbers the file lacks are NaN.
struct ReconInstance {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::uint16_t id = 0;     ///< Instance id, as in FID-instances.png and ObjectPoint::instance.
  int class_id = 0;         ///< Predicted class (not trusted by the evaluation).
  std::string class_name;
  double score = kNaN;
  double w = kNaN;          ///< Contour points considered ("m" of Table 4).
  double k = kNaN;          ///< Points reconstructed.
  double kept = kNaN;       ///< Points kept by BCC-Drop.
  double dropped = kNaN;    ///< Points dropped by BCC-Drop.
  std::map<std::string, double> stage_ms;  ///< Per-instance stage times, when written.
};

/// Everything `objrecon run` wrote for one frame.
struct ReconFrame {
  std::vector<ObjectPoint> points;         ///< FID.ply.
  LabelImage instances;                    ///< FID-instances.png (16-bit instance id per pixel).
  std::vector<ReconInstance> meta;         ///< FID.json "instances".
  std::map<std::string, double> stage_ms;  ///< FID.json "stage_ms" (e.g. segment, vjtr, bcc_drop).
  std::string units = "metres";            ///< FID.json "units" ("metres" when absent).
};

/// Whether `dir` holds FID.json for `frame_id` (the file the other two are checked against).
[[nodiscard]] bool has_recon_frame(const std::filesystem::path& dir, const std::string& frame_id);

/// Reads the three files of one frame. Throws io::IoError naming the file for a missing or
/// corrupt file, JSON without an "instances" array, "units" other than "metres" (normalised
/// Eq. (12)-(14) output cannot be compared with metric ground truth), an instance image that is
/// not width x height, or a point whose pixel lies outside it.
[[nodiscard]] ReconFrame read_recon_frame(const std::filesystem::path& dir, const std::string& frame_id,
                                          int width, int height);

/// Before any frame is read: every FID.ply beside an FID.json in `dir` passes io::check_ply
/// (size, layout, declared count), and every `models_dir/NAME/textured_simple.obj` of the class
/// names passes io::check_obj. So an oversized file is refused before a frame is decoded.
/// Throws io::IoError naming the file.
void check_inputs(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& models_dir,
                  const std::vector<std::string>& class_names);

/// The model check of check_inputs alone (for commands that read no reconstruction).
void check_models(const std::filesystem::path& models_dir, const std::vector<std::string>& class_names);

}  // namespace objrecon::eval
