#include "objrecon/vjtr_dnn/learned_depth.hpp"

#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <stdexcept>
#include <string>

#include "opencv_thread_scope.hpp"

namespace objrecon::vjtr_dnn {

void LearnedDepthParams::validate() const {
  if (model.empty()) throw std::invalid_argument("LearnedDepthParams.model: no model file given");
  if (threads < 0) throw std::invalid_argument("LearnedDepthParams.threads: must be >= 0");
}

struct LearnedDepth::Impl {
  VjtrModelMeta meta;
  std::string name;
  int threads = 1;
  mutable std::mutex mutex;  ///< forward() is not const and its output aliases the net.
  mutable cv::dnn::Net net;
};

LearnedDepth::LearnedDepth(const LearnedDepthParams& params) : impl_(std::make_unique<Impl>()) {
  params.validate();
  VjtrModelFile f = read_vjtr_model(params.model);
  impl_->meta = f.meta;
  impl_->name = params.model.string();
  impl_->threads = params.threads;
  try {
    impl_->net =
        cv::dnn::readNetFromONNX(reinterpret_cast<const char*>(f.onnx.data()), f.onnx.size());
    impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(impl_->name + ": the ONNX graph cannot be read by OpenCV DNN (" +
                             e.err + ")");
  }
  if (impl_->net.empty()) throw std::runtime_error(impl_->name + ": the ONNX graph is empty");
}

LearnedDepth::~LearnedDepth() = default;

const VjtrModelMeta& LearnedDepth::meta() const { return impl_->meta; }

CropParams LearnedDepth::crop_params() const {
  CropParams p;
  p.size = impl_->meta.size;
  p.scale_m = impl_->meta.scale_m;
  p.clip = impl_->meta.clip;
  p.stride = impl_->meta.stride;
  p.lattice_a = impl_->meta.lattice_a;
  return p;
}

std::vector<float> LearnedDepth::forward(const std::vector<float>& input, int batch) const {
  const int n = impl_->meta.size;
  const int c = static_cast<int>(impl_->meta.channels.size());
  const std::size_t per = static_cast<std::size_t>(c) * n * n;
  if (batch < 1 || input.size() != per * static_cast<std::size_t>(batch))
    throw std::invalid_argument(impl_->name + ": forward: input of " +
                                std::to_string(input.size()) + " values is not " +
                                std::to_string(batch) + " x " + std::to_string(per));
  const int sizes[] = {batch, c, n, n};
  const cv::Mat blob(4, sizes, CV_32F, const_cast<float*>(input.data()));
  std::lock_guard<std::mutex> lock(impl_->mutex);
  OpenCvThreadScope scope(impl_->threads);
  cv::Mat out;
  try {
    impl_->net.setInput(blob, "input");
    out = impl_->net.forward("output");
  } catch (const cv::Exception& e) {
    throw std::runtime_error(impl_->name + ": forward pass failed (" + e.err + ")");
  }
  const std::size_t want = static_cast<std::size_t>(batch) * 2 * n * n;
  if (out.type() != CV_32F || out.total() != want)
    throw std::runtime_error(impl_->name + ": the graph's output is not " + std::to_string(batch) +
                             " x 2 x " + std::to_string(n) + " x " + std::to_string(n));
  const cv::Mat cont = out.isContinuous() ? out : out.clone();
  const auto* p = cont.ptr<float>();
  return std::vector<float>(p, p + want);
}

std::vector<DepthEstimate> LearnedDepth::estimate(const Frame& frame,
                                                  const std::vector<Instance>& instances) const {
  const CropParams cp = crop_params();
  const int n = cp.size;
  const std::size_t nn = static_cast<std::size_t>(n) * n;
  const auto& chans = impl_->meta.channels;
  std::vector<DepthEstimate> out(instances.size());
  std::vector<Crop> crops(instances.size());
  std::vector<std::size_t> batch_of;  // instance index of each batch entry
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const BBox box = instances[i].box.empty() ? mask_bbox(instances[i].mask) : instances[i].box;
    if (box.empty()) continue;
    crops[i] = build_crop(frame, instances[i].mask, box, cp);
    if (!crops[i].empty()) batch_of.push_back(i);
  }
  if (batch_of.empty()) return out;
  std::vector<float> input(batch_of.size() * chans.size() * nn);
  for (std::size_t b = 0; b < batch_of.size(); ++b) {
    const Crop& c = crops[batch_of[b]];
    for (std::size_t k = 0; k < chans.size(); ++k) {
      const float* src = c.x.data() + static_cast<std::size_t>(chans[k]) * nn;
      std::copy(src, src + nn,
                input.begin() + static_cast<std::ptrdiff_t>((b * chans.size() + k) * nn));
    }
  }
  const std::vector<float> y = forward(input, static_cast<int>(batch_of.size()));
  for (std::size_t b = 0; b < batch_of.size(); ++b) {
    const Crop& c = crops[batch_of[b]];
    DepthEstimate& e = out[batch_of[b]];
    e.u0 = c.u0;
    e.v0 = c.v0;
    e.side = c.side;
    e.n = n;
    e.depth.resize(nn);
    e.confidence.resize(nn);
    const float* r = y.data() + b * 2 * nn;
    const float* conf = r + nn;
    for (std::size_t q = 0; q < nn; ++q) {
      e.depth[q] = c.z_med + cp.scale_m * r[q];  // Eq. (8): W from the learned code
      e.confidence[q] = conf[q];
    }
  }
  return out;
}

}  // namespace objrecon::vjtr_dnn
