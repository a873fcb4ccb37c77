// The .yolact model container of the YOLACT++ segmenter (segment_dnn::parse_model_file, in memory).
#include <cstdlib>
#include <stdexcept>

#include "objrecon/segment_dnn/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto m = objrecon::segment_dnn::parse_model_file(data, size, "fuzz.yolact");
    if (m.main_onnx.empty() ||
        m.meta.class_names.size() + 1 != static_cast<std::size_t>(m.meta.num_classes))
      std::abort();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
