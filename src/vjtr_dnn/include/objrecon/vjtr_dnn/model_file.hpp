// The `.vjtr` model file of learned VJTR (docs/vjtr-learned.md "Model file"):
//   magic "ORVJTR\0\0" | u32 version = 1 | u32 J | J bytes JSON | u64 A | A bytes ONNX
// (little-endian, nothing after). The parser is a pure function over bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace objrecon::vjtr_dnn {

/// The JSON metadata, validated.
struct VjtrModelMeta {
  std::string combo;  ///< Input combination of Table 3: "CDM", "CD", "DM" or "D".
  std::vector<int>
      channels;   ///< Indices into the 7 crop channels (crop.hpp), 1..7 distinct, with 3 (D).
  int size = 64;  ///< Crop side N, cells; multiple of 32 in [32, 256].
  float scale_m = 0.05f;  ///< Metres per unit of the D channel and the output depth, > 0.
  float clip = 4.0f;      ///< |D| is clipped to this, > 0.
  int stride = 5;         ///< 2DM lattice: (u + lattice_a v) mod stride == 0.
  int lattice_a = 2;
  int depth = 0;           ///< Residual pattern (18/34/50/152), informational.
  std::size_t params = 0;  ///< Parameter count, informational.
};

struct VjtrModelFile {
  VjtrModelMeta meta;
  std::vector<std::uint8_t> onnx;  ///< The graph: "input" (B, C, N, N) -> "output" (B, 2, N, N).
};

/// Parses a whole file held in memory; every error starts with `name`: "<name>: not an objrecon
/// .vjtr model (bad magic)", "<name>: truncated (...)", "<name>: bad metadata: ...".
/// Throws std::runtime_error.
[[nodiscard]] VjtrModelFile parse_vjtr_model(const std::uint8_t* data, std::size_t size,
                                             const std::string& name);

/// Reads and parses a file; errors name the path. Throws std::runtime_error.
[[nodiscard]] VjtrModelFile read_vjtr_model(const std::filesystem::path& path);

/// Serialises (the inverse of parse_vjtr_model; for tests and tools).
[[nodiscard]] std::vector<std::uint8_t> write_vjtr_model_bytes(
    const std::string& metadata_json, const std::vector<std::uint8_t>& onnx);

}  // namespace objrecon::vjtr_dnn
