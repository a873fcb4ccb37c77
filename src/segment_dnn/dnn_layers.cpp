#include "objrecon/segment_dnn/dnn_layers.hpp"

#include <algorithm>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/dnn/layer.details.hpp>
#include <opencv2/dnn/shape_utils.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "objrecon/segment_dnn/deform_conv.hpp"

#if defined(__SANITIZE_THREAD__)
#define OBJRECON_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define OBJRECON_TSAN 1
#endif
#endif
#ifdef OBJRECON_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace objrecon::segment_dnn {

namespace {

// cv::parallel_for_ is a fork and a join: what the caller did before happens before each stripe,
// and each stripe happens before it returns. OpenCV's pool (TBB) synchronises in code that
// ThreadSanitizer does not instrument, so a TSan build declares both edges to it (no-ops in other
// builds); races between stripes are still reported.
void happens_before(const void* token) {
#ifdef OBJRECON_TSAN
  __tsan_release(const_cast<void*>(token));
#else
  (void)token;
#endif
}
void happens_after(const void* token) {
#ifdef OBJRECON_TSAN
  __tsan_acquire(const_cast<void*>(token));
#else
  (void)token;
#endif
}

/// cv::parallel_for_ over [0, n) with the fork and join edges above. The body object is made
/// before the fork (the lambda overload would copy it into a std::function inside OpenCV's header,
/// after it).
template <class F>
void parallel_stripes(int n, F f) {
  class Body final : public cv::ParallelLoopBody {
   public:
    explicit Body(F fn) : fn_(std::move(fn)) {}
    void operator()(const cv::Range& r) const override {
      happens_after(&fork_);
      fn_(r);
      happens_before(&join_);
    }
    const char* fork() const { return &fork_; }
    const char* join() const { return &join_; }

   private:
    F fn_;
    char fork_ = 0, join_ = 0;
  };
  const Body body(std::move(f));
  happens_before(body.fork());
  cv::parallel_for_(cv::Range(0, n), body);
  happens_after(body.join());
}

/// DCNv2 forward over the DeformConvShape kernel; positions split across OpenCV's thread pool.
class DeformConvLayer final : public cv::dnn::Layer {
 public:
  explicit DeformConvLayer(const cv::dnn::LayerParams& p) : cv::dnn::Layer(p) {
    stride_ = p.get<int>("stride", 1);
    padding_ = p.get<int>("padding", 0);
    dilation_ = p.get<int>("dilation", 1);
    if (stride_ < 1 || padding_ < 0 || dilation_ < 1)
      CV_Error(cv::Error::StsBadArg, "objrecon.DeformConv2d " + p.name + ": bad stride/padding/dilation");
  }
  static cv::Ptr<cv::dnn::Layer> create(cv::dnn::LayerParams& p) { return cv::makePtr<DeformConvLayer>(p); }

  bool getMemoryShapes(const std::vector<cv::dnn::MatShape>& inputs, int, std::vector<cv::dnn::MatShape>& outputs,
                       std::vector<cv::dnn::MatShape>&) const override {
    CV_CheckGE(inputs.size(), static_cast<std::size_t>(2), "objrecon.DeformConv2d: needs x and offset_mask");
    const cv::dnn::MatShape& x = inputs[0];
    CV_CheckEQ(x.size(), static_cast<std::size_t>(4), "objrecon.DeformConv2d: x must be NCHW");
    const cv::dnn::MatShape w = weight_shape(inputs);
    CV_CheckEQ(w.size(), static_cast<std::size_t>(4), "objrecon.DeformConv2d: weight must be [Cout, Cin, kh, kw]");
    CV_CheckEQ(w[1], x[1], "objrecon.DeformConv2d: weight and x channels differ");
    const DeformConvShape s = shape_of(x, w);
    const cv::dnn::MatShape& om = inputs[1];
    CV_CheckEQ(om.size(), static_cast<std::size_t>(4), "objrecon.DeformConv2d: offset_mask must be NCHW");
    CV_CheckEQ(om[1], 3 * s.taps(), "objrecon.DeformConv2d: offset_mask must have 3 * kh * kw channels");
    CV_CheckEQ(om[2], s.out_height(), "objrecon.DeformConv2d: offset_mask height differs from the output's");
    CV_CheckEQ(om[3], s.out_width(), "objrecon.DeformConv2d: offset_mask width differs from the output's");
    outputs.assign(1, cv::dnn::MatShape{x[0], w[0], s.out_height(), s.out_width()});
    return false;
  }

  void forward(cv::InputArrayOfArrays in_arr, cv::OutputArrayOfArrays out_arr, cv::OutputArrayOfArrays) override {
    std::vector<cv::Mat> in, out;
    in_arr.getMatVector(in);
    out_arr.getMatVector(out);
    const cv::Mat& weight = blobs.empty() ? in.at(2) : blobs[0];
    const cv::Mat* bias = blobs.size() > 1 ? &blobs[1] : (blobs.empty() && in.size() > 3 ? &in[3] : nullptr);
    const cv::dnn::MatShape xs = cv::dnn::shape(in[0]);
    const DeformConvShape s = shape_of(xs, cv::dnn::shape(weight));
    s.validate();
    CV_CheckTypeEQ(in[0].type(), CV_32F, "objrecon.DeformConv2d: float32 only");
    CV_Assert(weight.isContinuous() && in[0].isContinuous() && in[1].isContinuous() && out[0].isContinuous());
    const int L = s.out_height() * s.out_width();
    const std::size_t x_step = static_cast<std::size_t>(s.in_channels) * s.height * s.width;
    const std::size_t om_step = static_cast<std::size_t>(3 * s.taps()) * L;
    const std::size_t out_step = static_cast<std::size_t>(s.out_channels) * L;
    const float* bp = bias != nullptr ? bias->ptr<float>() : nullptr;
    // Up to 4 stripes per OpenCV thread, of at least 64 positions; each has its own columns buffer.
    const int stripes = std::clamp((L + 63) / 64, 1, 4 * std::max(cv::getNumThreads(), 1));
    const int stripe = (L + stripes - 1) / stripes;
    for (int b = 0; b < xs[0]; ++b) {
      const float* x = in[0].ptr<float>() + b * x_step;
      const float* om = in[1].ptr<float>() + b * om_step;
      float* y = out[0].ptr<float>() + b * out_step;
      parallel_stripes(stripes, [&](const cv::Range& r) {
        std::vector<float> scratch;
        for (int i = r.start; i < r.end; ++i)
          deform_conv2d(s, x, om, weight.ptr<float>(), bp, y, i * stripe, (i + 1) * stripe, scratch);
      });
    }
  }

 private:
  int stride_ = 1, padding_ = 0, dilation_ = 1;

  [[nodiscard]] cv::dnn::MatShape weight_shape(const std::vector<cv::dnn::MatShape>& inputs) const {
    if (!blobs.empty()) return cv::dnn::shape(blobs[0]);
    CV_CheckGE(inputs.size(), static_cast<std::size_t>(3), "objrecon.DeformConv2d: no weight");
    return inputs[2];
  }
  [[nodiscard]] DeformConvShape shape_of(const cv::dnn::MatShape& x, const cv::dnn::MatShape& w) const {
    DeformConvShape s;
    s.in_channels = x[1];
    s.height = x[2];
    s.width = x[3];
    s.out_channels = w[0];
    s.kernel_h = w[2];
    s.kernel_w = w[3];
    s.stride = stride_;
    s.padding = padding_;
    s.dilation = dilation_;
    return s;
  }
};

}  // namespace

void register_dnn_layers() {
  static std::once_flag once;
  std::call_once(once, [] { cv::dnn::LayerFactory::registerLayer("objrecon.DeformConv2d", DeformConvLayer::create); });
}

}  // namespace objrecon::segment_dnn
