// YOLACT++ instance segmentation through OpenCV DNN (ONNX), the `yolact` backend of
// segment::InstanceSegmenter. Contract: docs/yolact.md.
//
// Threads: OpenCV DNN runs its layers (and the DeformConv2d layer's stripes) on OpenCV's
// process-wide thread pool. With YolactParams::threads > 0, segment()/forward() set that pool to
// `threads` (cv::setNumThreads) for the duration of the call, under the segmenter's lock, and
// restore the previous value afterwards; with 0 they leave it alone. Nothing else global is
// touched, apart from the once-per-process layer registration (register_dnn_layers()).
//
// Logging: OpenCV's ONNX importer logs one warning per DeformConv2d node ("missing dispatch map
// for domain='objrecon'") through OpenCV's own logger while the constructor reads the graph;
// applications that want silence lower cv::utils::logging's level (objrecon's CLI does).
//
// Thread-safety: cv::dnn::Net::forward is not const and its outputs alias the net's buffers, so
// every call that runs a net holds one mutex per segmenter for the whole call; concurrent calls
// are safe and run one after the other. Use one segmenter per thread for parallel inference.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "objrecon/segment/segmenter.hpp"
#include "objrecon/segment_dnn/fast_nms.hpp"
#include "objrecon/segment_dnn/model_file.hpp"

namespace objrecon::segment_dnn {

struct YolactParams {
  std::filesystem::path model;  ///< The `.yolact` file (required).
  /// Instances whose mask score (box score x predicted mask IoU, docs/yolact.md step 6) is below
  /// this are dropped. Default 0.3: the official evaluation keeps everything above 0.05 for AP;
  /// 0.3 drops the bulk of the low-confidence duplicates and background hits of a trained model
  /// while keeping true objects, which the later stages (VJTR, BCC-Drop) need. Range [0, 1].
  float score_threshold = 0.3f;
  int threads = 0;  ///< OpenCV thread-pool size during a call (0 = leave OpenCV's setting).
  /// Number of object classes (without background) the caller expects, e.g. the source's class
  /// list; a model for another number is refused. Unset = accept any.
  std::optional<int> expected_classes;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// The four outputs of the main graph, copied out of the net.
struct RawOutputs {
  int num_priors = 0, num_classes = 0, mask_dim = 0, proto_h = 0, proto_w = 0;
  std::vector<float> loc;    ///< N x 4.
  std::vector<float> conf;   ///< N x num_classes (softmax; applied here when the graph does not).
  std::vector<float> mask;   ///< N x mask_dim (tanh; applied here when the graph does not).
  std::vector<float> proto;  ///< proto_h x proto_w x mask_dim (ReLU).
};

/// One detection after Fast NMS with its mask.
struct YolactDetection {
  Detection det;           ///< Prior, 0-based class, box score, normalised box.
  /// Predicted mask IoU for det.class_index (1 without rescoring). 0 when not computed: the
  /// mask-IoU net runs only for box scores >= the minimum mask score asked for, since a mask
  /// score (box score x IoU, IoU <= 1) below it cannot reach it.
  float mask_iou = 1.0f;
  float mask_score = 0;    ///< det.score * mask_iou (det.score when rescore_mask is false).
  MaskImage mask;          ///< Full resolution (empty when below the score threshold asked for).
};

/// Splits segment() into its parts for tests and benchmarks.
class YolactSegmenter final : public segment::InstanceSegmenter {
 public:
  /// Reads and checks the model (metadata, both graphs, output shapes by one forward pass).
  /// Throws std::runtime_error "<model>: <problem>" or std::invalid_argument for bad params.
  explicit YolactSegmenter(YolactParams params);
  ~YolactSegmenter() override;
  YolactSegmenter(const YolactSegmenter&) = delete;
  YolactSegmenter& operator=(const YolactSegmenter&) = delete;

  /// Instances with mask score >= score_threshold and a non-empty mask, in decreasing mask score:
  /// class_id = class_ids[c], class_name = class_names[c], full-resolution mask, tight box.
  [[nodiscard]] std::vector<Instance> segment(const Frame& frame) const override;
  [[nodiscard]] std::string name() const override { return "yolact"; }

  [[nodiscard]] const YolactMetadata& metadata() const;
  [[nodiscard]] const YolactParams& params() const;
  [[nodiscard]] const std::vector<Prior>& priors() const;

  /// Step 1: the network input of a colour image.
  [[nodiscard]] std::vector<float> preprocess(const ColorImage& color) const;
  /// The main graph on an input blob [1, 3, H, W].
  [[nodiscard]] RawOutputs forward(const std::vector<float>& input) const;
  /// Steps 2-5 on raw outputs for a frame of width x height: every Fast NMS detection in its
  /// order, masks up-sampled for those with mask_score >= min_mask_score.
  [[nodiscard]] std::vector<YolactDetection> postprocess(const RawOutputs& raw, int width, int height,
                                                         float min_mask_score) const;
  /// The mask-IoU graph on `count` masks [count, 1, Hp, Wp]: [count, num_classes - 1] row-major.
  /// Throws std::logic_error when the model has no mask-IoU graph.
  [[nodiscard]] std::vector<float> mask_iou(const std::vector<float>& masks, int count) const;
  /// preprocess + forward + postprocess.
  [[nodiscard]] std::vector<YolactDetection> detect(const ColorImage& color, float min_mask_score) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace objrecon::segment_dnn
