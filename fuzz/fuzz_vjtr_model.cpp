// The .vjtr model container of learned VJTR (vjtr_dnn::parse_vjtr_model, in memory).
#include <cstdlib>
#include <stdexcept>

#include "objrecon/vjtr_dnn/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto m = objrecon::vjtr_dnn::parse_vjtr_model(data, size, "fuzz.vjtr");
    if (m.onnx.empty() || m.onnx.size() > size) std::abort();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
