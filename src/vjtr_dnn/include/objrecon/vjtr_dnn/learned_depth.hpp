// Learned VJTR's estimator: the crops of all instances of a frame through the network in one
// batch (OpenCV DNN, ONNX from a `.vjtr` file); output depth = z_med + scale * r, and the
// confidence, per cell. Plugs into core as ReconstructParams::estimator (DepthMode::Learned).
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "objrecon/core/depth_estimate.hpp"
#include "objrecon/vjtr_dnn/crop.hpp"
#include "objrecon/vjtr_dnn/model_file.hpp"

namespace objrecon::vjtr_dnn {

struct LearnedDepthParams {
  std::filesystem::path model;  ///< The `.vjtr` file (required).
  int threads = 1;              ///< OpenCV DNN threads during a forward pass (0 = leave as is).
  void validate() const;        ///< Throws std::invalid_argument.
};

class LearnedDepth final : public DepthEstimator {
 public:
  /// Reads the model; throws std::runtime_error "<model>: <problem>" for a missing, corrupt or
  /// unloadable file.
  explicit LearnedDepth(const LearnedDepthParams& params);
  ~LearnedDepth() override;
  LearnedDepth(const LearnedDepth&) = delete;
  LearnedDepth& operator=(const LearnedDepth&) = delete;

  [[nodiscard]] std::vector<DepthEstimate> estimate(
      const Frame& frame, const std::vector<Instance>& instances) const override;

  /// The network alone: `batch` inputs of meta().channels.size() x N x N (channel-major) ->
  /// batch x 2 x N x N (corrected relative depth, confidence). Thread-safe (locks).
  [[nodiscard]] std::vector<float> forward(const std::vector<float>& input, int batch) const;

  [[nodiscard]] const VjtrModelMeta& meta() const;
  [[nodiscard]] CropParams crop_params() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace objrecon::vjtr_dnn
