#include "objrecon/segment_dnn/yolact.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <stdexcept>

#include "objrecon/segment_dnn/dnn_layers.hpp"
#include "objrecon/segment_dnn/masks.hpp"
#include "objrecon/segment_dnn/preprocess.hpp"
#include "opencv_thread_scope.hpp"

namespace objrecon::segment_dnn {

void YolactParams::validate() const {
  if (model.empty()) throw std::invalid_argument("YolactParams.model: empty path");
  if (!(score_threshold >= 0.0f && score_threshold <= 1.0f))
    throw std::invalid_argument("YolactParams.score_threshold: must be within [0, 1]");
  if (threads < 0) throw std::invalid_argument("YolactParams.threads: must be >= 0");
  if (expected_classes && *expected_classes < 1) throw std::invalid_argument("YolactParams.expected_classes: must be >= 1");
}

namespace {

/// Views of the four outputs, into the net's buffers or into RawOutputs.
struct Views {
  MatrixView loc, conf, mask, proto;
};

cv::dnn::Net read_net(const std::vector<std::uint8_t>& bytes, const std::string& name, const char* which) {
  try {
    cv::dnn::Net net = cv::dnn::readNetFromONNX(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return net;
  } catch (const cv::Exception& e) {
    throw std::runtime_error(name + ": the " + which + " ONNX graph cannot be read by OpenCV DNN (" + e.err + ")");
  }
}

/// Row-wise softmax (as torch: subtract the row maximum, exp, divide by the sum).
void softmax_rows(const float* in, int rows, int cols, float* out) {
  for (int r = 0; r < rows; ++r) {
    const float* a = in + static_cast<std::size_t>(r) * cols;
    float* o = out + static_cast<std::size_t>(r) * cols;
    const float mx = *std::max_element(a, a + cols);
    float sum = 0.0f;
    for (int c = 0; c < cols; ++c) sum += (o[c] = std::exp(a[c] - mx));
    for (int c = 0; c < cols; ++c) o[c] /= sum;
  }
}

std::string shape_str(const cv::Mat& m) {
  std::string s = "[";
  for (int i = 0; i < m.dims; ++i) s += (i ? ", " : "") + std::to_string(m.size[i]);
  return s + "]";
}

}  // namespace

struct YolactSegmenter::Impl {
  YolactParams params;
  YolactMetadata meta;
  std::vector<Prior> priors;
  PreprocessParams pre;
  mutable std::mutex mutex;  ///< Guards both nets and `outs` (forward is not const; outputs alias the net).
  mutable cv::dnn::Net main_net;
  mutable cv::dnn::Net iou_net;
  bool has_iou = false;
  mutable std::vector<cv::Mat> outs;
  mutable std::vector<float> conf_buf;  ///< Softmax of the conf logits, when the graph does not apply it.

  /// Runs the main graph; the views alias `outs`. Caller holds `mutex`.
  Views forward_main(const std::vector<float>& input) const {
    const std::size_t expect = 3ull * static_cast<std::size_t>(meta.input_width) * meta.input_height;
    if (input.size() != expect) throw std::invalid_argument("YolactSegmenter: input blob has the wrong size");
    const int dims[4] = {1, 3, meta.input_height, meta.input_width};
    const cv::Mat blob(4, dims, CV_32F, const_cast<float*>(input.data()));
    try {
      main_net.setInput(blob, "input");
      main_net.forward(outs, std::vector<cv::String>{"loc", "conf", "mask", "proto"});
    } catch (const cv::Exception& e) {
      throw std::runtime_error(params.model.string() + ": the network failed (" + e.err + ")");
    }
    const int N = static_cast<int>(meta.num_priors), C = meta.num_classes, K = meta.mask_dim;
    auto check = [&](const cv::Mat& m, const char* what, std::size_t total, const std::string& want) {
      if (m.type() != CV_32F || m.total() != total || !m.isContinuous())
        throw std::runtime_error(params.model.string() + ": output '" + what + "' is " + shape_str(m) +
                                 " but the metadata says " + want);
    };
    const std::string n = std::to_string(N);
    check(outs[0], "loc", static_cast<std::size_t>(N) * 4, "[1, " + n + ", 4]");
    check(outs[1], "conf", static_cast<std::size_t>(N) * C, "[1, " + n + ", " + std::to_string(C) + "]");
    check(outs[2], "mask", static_cast<std::size_t>(N) * K, "[1, " + n + ", " + std::to_string(K) + "]");
    check(outs[3], "proto", static_cast<std::size_t>(meta.proto_height) * meta.proto_width * K,
          "[1, " + std::to_string(meta.proto_height) + ", " + std::to_string(meta.proto_width) + ", " + std::to_string(K) + "]");
    const float* conf = outs[1].ptr<float>();
    if (!meta.graph_softmax) {
      conf_buf.resize(static_cast<std::size_t>(N) * C);
      softmax_rows(conf, N, C, conf_buf.data());
      conf = conf_buf.data();
    }
    return {{outs[0].ptr<float>(), N, 4},
            {conf, N, C},
            {outs[2].ptr<float>(), N, K},
            {outs[3].ptr<float>(), meta.proto_height * meta.proto_width, K}};
  }

  /// The mask-IoU graph on a [M, 1, Hp, Wp] blob; the result aliases the net. Caller holds `mutex`.
  cv::Mat run_iou(const cv::Mat& blob) const {
    const int M = blob.size[0];
    cv::Mat r;
    try {
      iou_net.setInput(blob, "masks");
      r = iou_net.forward("maskiou");
    } catch (const cv::Exception& e) {
      throw std::runtime_error(params.model.string() + ": the mask-IoU network failed (" + e.err + ")");
    }
    const int C1 = meta.num_classes - 1;
    if (r.type() != CV_32F || r.total() != static_cast<std::size_t>(M) * C1)
      throw std::runtime_error(params.model.string() + ": output 'maskiou' is " + shape_str(r) + " but expected [" +
                               std::to_string(M) + ", " + std::to_string(C1) + "]");
    return r.isContinuous() ? r : r.clone();
  }

  /// Predicted mask IoU of each cropped mask for its class. Caller holds `mutex`.
  std::vector<float> mask_iou(const std::vector<ProtoMask>& masks, const std::vector<Detection>& dets) const {
    std::vector<float> out(masks.size(), 1.0f);
    if (!has_iou || masks.empty()) return out;
    const int M = static_cast<int>(masks.size());
    const int dims[4] = {M, 1, meta.proto_height, meta.proto_width};
    cv::Mat blob(4, dims, CV_32F);
    const std::size_t plane = static_cast<std::size_t>(meta.proto_height) * meta.proto_width;
    for (int i = 0; i < M; ++i) {
      const auto& d = masks[static_cast<std::size_t>(i)].data;
      std::copy(d.begin(), d.end(), blob.ptr<float>() + static_cast<std::size_t>(i) * plane);
    }
    const cv::Mat rc = run_iou(blob);
    const int C1 = meta.num_classes - 1;
    for (int i = 0; i < M; ++i)
      out[static_cast<std::size_t>(i)] = rc.ptr<float>()[static_cast<std::size_t>(i) * C1 + dets[static_cast<std::size_t>(i)].class_index];
    return out;
  }

  /// Steps 2-5. Caller holds `mutex` (the mask-IoU net runs here).
  /// `raw_tanh_applied`: the mask coefficients in `v` are already through tanh.
  std::vector<YolactDetection> postprocess(const Views& v, int width, int height, float min_mask_score,
                                           bool raw_tanh_applied) const {
    if (width <= 0 || height <= 0) throw std::invalid_argument("YolactSegmenter: frame size must be > 0");
    const std::vector<Box> boxes = decode_boxes(v.loc, priors, meta.variances);
    const std::vector<Detection> dets = fast_nms(boxes, v.conf, meta.nms);
    std::vector<YolactDetection> out(dets.size());
    if (dets.empty()) return out;
    const int K = meta.mask_dim;
    std::vector<float> coeffs(dets.size() * static_cast<std::size_t>(K));
    for (std::size_t i = 0; i < dets.size(); ++i) std::copy_n(v.mask.row(dets[i].prior), K, coeffs.begin() + static_cast<long>(i * K));
    if (!raw_tanh_applied) {
      for (float& c : coeffs) c = std::tanh(c);
    }
    std::vector<ProtoMask> masks =
        assemble_masks(v.proto, meta.proto_width, meta.proto_height, {coeffs.data(), static_cast<int>(dets.size()), K});
    for (std::size_t i = 0; i < dets.size(); ++i) crop_mask(masks[i], dets[i].box);
    // The mask-IoU net runs only on detections that can reach min_mask_score: mask score = box
    // score x IoU with IoU <= 1, so a box score below it cannot (the others get IoU 0).
    std::vector<float> iou(dets.size(), meta.rescore_mask ? 0.0f : 1.0f);
    if (meta.rescore_mask) {
      std::vector<std::size_t> sel;
      for (std::size_t i = 0; i < dets.size(); ++i) {
        if (dets[i].score >= min_mask_score) sel.push_back(i);
      }
      std::vector<ProtoMask> sel_masks;
      std::vector<Detection> sel_dets;
      for (std::size_t i : sel) {
        sel_masks.push_back(masks[i]);
        sel_dets.push_back(dets[i]);
      }
      const std::vector<float> r = mask_iou(sel_masks, sel_dets);
      for (std::size_t k = 0; k < sel.size(); ++k) iou[sel[k]] = r[k];
    }
    const ResampleTaps xs = resample_taps(meta.proto_width, width);
    const ResampleTaps ys = resample_taps(meta.proto_height, height);
    for (std::size_t i = 0; i < dets.size(); ++i) {
      auto& d = out[i];
      d.det = dets[i];
      d.mask_iou = iou[i];
      d.mask_score = meta.rescore_mask ? dets[i].score * iou[i] : dets[i].score;
      if (d.mask_score >= min_mask_score) d.mask = upsample_threshold(masks[i], xs, ys, dets[i].box);
    }
    return out;
  }
};

YolactSegmenter::YolactSegmenter(YolactParams params) : impl_(std::make_unique<Impl>()) {
  params.validate();
  Impl& m = *impl_;
  m.params = std::move(params);
  const std::string name = m.params.model.string();
  YolactModelFile file = read_model_file(m.params.model);
  m.meta = std::move(file.meta);
  const int classes = m.meta.num_classes - 1;
  if (m.params.expected_classes && *m.params.expected_classes != classes)
    throw std::runtime_error(name + ": model has " + std::to_string(classes) + " classes but the source has " +
                             std::to_string(*m.params.expected_classes));
  m.priors = make_priors(m.meta.priors);
  m.pre.width = m.meta.input_width;
  m.pre.height = m.meta.input_height;
  m.pre.mean_bgr = m.meta.mean_bgr;
  m.pre.std_bgr = m.meta.std_bgr;
  m.pre.rgb = m.meta.input_rgb;
  register_dnn_layers();
  m.main_net = read_net(file.main_onnx, name, "main");
  m.has_iou = !file.maskiou_onnx.empty();
  if (m.has_iou) m.iou_net = read_net(file.maskiou_onnx, name, "mask-IoU");
  // One pass on a zero image checks the output shapes against the metadata.
  std::lock_guard<std::mutex> lock(m.mutex);
  OpenCvThreadScope threads(m.params.threads);
  (void)m.forward_main(std::vector<float>(3ull * m.meta.input_width * m.meta.input_height, 0.0f));
}

YolactSegmenter::~YolactSegmenter() = default;

const YolactMetadata& YolactSegmenter::metadata() const { return impl_->meta; }
const YolactParams& YolactSegmenter::params() const { return impl_->params; }
const std::vector<Prior>& YolactSegmenter::priors() const { return impl_->priors; }

std::vector<float> YolactSegmenter::preprocess(const ColorImage& color) const {
  return make_input_blob(color, impl_->pre);
}

RawOutputs YolactSegmenter::forward(const std::vector<float>& input) const {
  const Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  OpenCvThreadScope threads(m.params.threads);
  const Views v = m.forward_main(input);
  RawOutputs r;
  r.num_priors = v.loc.rows;
  r.num_classes = v.conf.cols;
  r.mask_dim = v.mask.cols;
  r.proto_h = m.meta.proto_height;
  r.proto_w = m.meta.proto_width;
  auto copy = [](const MatrixView& mv) { return std::vector<float>(mv.data, mv.data + static_cast<std::size_t>(mv.rows) * mv.cols); };
  r.loc = copy(v.loc);
  r.conf = copy(v.conf);
  r.mask = copy(v.mask);
  if (!m.meta.graph_tanh) {
    for (float& c : r.mask) c = std::tanh(c);
  }
  r.proto = copy(v.proto);
  return r;
}

std::vector<YolactDetection> YolactSegmenter::postprocess(const RawOutputs& raw, int width, int height,
                                                          float min_mask_score) const {
  const Impl& m = *impl_;
  const int N = static_cast<int>(m.meta.num_priors), C = m.meta.num_classes, K = m.meta.mask_dim;
  const auto P = static_cast<std::size_t>(m.meta.proto_height) * m.meta.proto_width;
  if (raw.loc.size() != static_cast<std::size_t>(N) * 4 || raw.conf.size() != static_cast<std::size_t>(N) * C ||
      raw.mask.size() != static_cast<std::size_t>(N) * K || raw.proto.size() != P * K)
    throw std::invalid_argument("YolactSegmenter::postprocess: raw outputs do not match the model");
  const Views v{{raw.loc.data(), N, 4}, {raw.conf.data(), N, C}, {raw.mask.data(), N, K}, {raw.proto.data(), static_cast<int>(P), K}};
  std::lock_guard<std::mutex> lock(m.mutex);
  OpenCvThreadScope threads(m.params.threads);
  return m.postprocess(v, width, height, min_mask_score, true);
}

std::vector<float> YolactSegmenter::mask_iou(const std::vector<float>& masks, int count) const {
  const Impl& m = *impl_;
  if (!m.has_iou) throw std::logic_error(m.params.model.string() + ": the model has no mask-IoU graph");
  const int dims[4] = {count, 1, m.meta.proto_height, m.meta.proto_width};
  if (count < 1 || masks.size() != static_cast<std::size_t>(count) * m.meta.proto_height * m.meta.proto_width)
    throw std::invalid_argument("YolactSegmenter::mask_iou: masks must be [count, 1, Hp, Wp]");
  const cv::Mat blob(4, dims, CV_32F, const_cast<float*>(masks.data()));
  std::lock_guard<std::mutex> lock(m.mutex);
  OpenCvThreadScope threads(m.params.threads);
  const cv::Mat r = m.run_iou(blob);
  return std::vector<float>(r.ptr<float>(), r.ptr<float>() + r.total());
}

std::vector<YolactDetection> YolactSegmenter::detect(const ColorImage& color, float min_mask_score) const {
  const Impl& m = *impl_;
  const std::vector<float> input = preprocess(color);
  std::lock_guard<std::mutex> lock(m.mutex);
  OpenCvThreadScope threads(m.params.threads);
  return m.postprocess(m.forward_main(input), color.width, color.height, min_mask_score, m.meta.graph_tanh);
}

std::vector<Instance> YolactSegmenter::segment(const Frame& frame) const {
  const Impl& m = *impl_;
  std::vector<YolactDetection> dets = detect(frame.color, m.params.score_threshold);
  std::vector<Instance> out;
  for (auto& d : dets) {
    if (d.mask_score < m.params.score_threshold || d.mask.empty()) continue;
    Instance inst;
    inst.box = mask_bbox(d.mask);
    if (inst.box.empty()) continue;
    const auto c = static_cast<std::size_t>(d.det.class_index);
    inst.class_id = m.meta.class_ids[c];
    inst.class_name = m.meta.class_names[c];
    inst.score = d.mask_score;
    inst.mask = std::move(d.mask);
    out.push_back(std::move(inst));
  }
  std::stable_sort(out.begin(), out.end(), [](const Instance& a, const Instance& b) { return a.score > b.score; });
  return out;
}

}  // namespace objrecon::segment_dnn
