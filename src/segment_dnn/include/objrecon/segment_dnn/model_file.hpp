// The `.yolact` model container (docs/yolact.md, "Model file"): magic, version, JSON metadata,
// the main ONNX graph and the optional mask-IoU graph. The parser is a pure function over bytes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "objrecon/segment_dnn/boxes.hpp"
#include "objrecon/segment_dnn/fast_nms.hpp"
#include "objrecon/segment_dnn/priors.hpp"

namespace objrecon::segment_dnn {

/// Limits of the container, checked before anything is allocated.
inline constexpr std::uint32_t kMaxMetadataBytes = 1u << 20;          // 1 MiB
inline constexpr std::uint64_t kMaxGraphBytes = 512ull << 20;         // 512 MiB

/// The JSON metadata, validated.
struct YolactMetadata {
  std::string config;                    ///< Free-form configuration name.
  int num_classes = 0;                   ///< Including background (conf column 0); >= 2.
  std::vector<std::string> class_names;  ///< num_classes - 1 names; conf column c >= 1 -> class_names[c - 1].
  std::vector<int> class_ids;            ///< objrecon class id of each name (>= 1, distinct).
  int input_width = 0, input_height = 0;  ///< Network input size, pixels.
  std::array<float, 3> mean_bgr{103.94f, 116.78f, 123.68f};
  std::array<float, 3> std_bgr{57.38f, 57.12f, 58.40f};
  /// Channel order of the network input after normalisation: "BGR" (default) or "RGB"
  /// (official checkpoints: normalised with the BGR means, then fed as RGB).
  bool input_rgb = false;
  PriorParams priors;
  std::size_t num_priors = 0;            ///< Equals priors.count().
  DecodeParams variances;
  int mask_dim = 32;
  int proto_width = 0, proto_height = 0;
  NmsParams nms;
  bool rescore_mask = true;              ///< Mask score = box score * predicted mask IoU.
  /// Whether the graph applies softmax to `conf` / tanh to `mask` ("conf_activation": "softmax"
  /// | "none", "mask_activation": "tanh" | "none"; default: it does). With "none" the C++ side
  /// applies them: softmax over every prior, tanh only to the coefficients of the detections.
  bool graph_softmax = true;
  bool graph_tanh = true;
};

struct YolactModelFile {
  YolactMetadata meta;
  std::vector<std::uint8_t> main_onnx;     ///< The main ONNX graph (non-empty).
  std::vector<std::uint8_t> maskiou_onnx;  ///< The mask-IoU ONNX graph (empty = none).
};

/// Parses a whole model file held in memory. `name` prefixes every error message
/// ("<name>: not an objrecon YOLACT model (bad magic)", "<name>: truncated (...)",
/// "<name>: bad metadata: ..."). Throws std::runtime_error. Never allocates more than `size`
/// plus the parsed JSON.
[[nodiscard]] YolactModelFile parse_model_file(const std::uint8_t* data, std::size_t size, const std::string& name);

/// Reads and parses a model file; errors name the path. Throws std::runtime_error.
[[nodiscard]] YolactModelFile read_model_file(const std::filesystem::path& path);

/// Serialises a model file (the inverse of parse_model_file, for tests and tools).
[[nodiscard]] std::vector<std::uint8_t> write_model_file_bytes(const std::string& metadata_json,
                                                               const std::vector<std::uint8_t>& main_onnx,
                                                               const std::vector<std::uint8_t>& maskiou_onnx);

}  // namespace objrecon::segment_dnn
