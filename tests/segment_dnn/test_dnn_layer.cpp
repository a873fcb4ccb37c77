// The OpenCV DNN layer "objrecon.DeformConv2d" in a net: registration, shapes, striped forward
// (larger than one stripe, batch 2), against the pure kernel.
#include <gtest/gtest.h>

#include <opencv2/dnn.hpp>
#include <random>

#include "objrecon/segment_dnn/deform_conv.hpp"
#include "objrecon/segment_dnn/dnn_layers.hpp"

namespace sd = objrecon::segment_dnn;

namespace {

cv::Mat random_blob(std::initializer_list<int> dims, std::mt19937& rng, float scale) {
  const std::vector<int> d(dims);
  cv::Mat m(static_cast<int>(d.size()), d.data(), CV_32F);
  std::normal_distribution<float> n(0.0f, scale);
  for (std::size_t i = 0; i < m.total(); ++i) m.ptr<float>()[i] = n(rng);
  return m;
}

}  // namespace

TEST(DnnLayer, DeformConvInANetMatchesTheKernel) {
  sd::register_dnn_layers();
  sd::register_dnn_layers();  // idempotent
  std::mt19937 rng(5);
  const int N = 2, Cin = 6, Cout = 5, H = 23, W = 31, stride = 2;
  const int Ho = (H + 2 - 3) / stride + 1, Wo = (W + 2 - 3) / stride + 1;
  cv::Mat x = random_blob({N, Cin, H, W}, rng, 1.0f);
  cv::Mat om = random_blob({N, 27, Ho, Wo}, rng, 2.0f);
  cv::Mat w = random_blob({Cout, Cin, 3, 3}, rng, 0.3f);
  cv::Mat b = random_blob({Cout, 1}, rng, 1.0f);  // the ONNX importer hands a 1-D bias as [C, 1]
  cv::dnn::Net net;
  net.setInputsNames({"x", "om"});
  cv::dnn::LayerParams lp;
  lp.set("stride", stride);
  lp.set("padding", 1);
  lp.set("dilation", 1);
  lp.blobs = {w, b};
  const int id = net.addLayer("dcn", "objrecon.DeformConv2d", lp);
  net.connect(0, 0, id, 0);
  net.connect(0, 1, id, 1);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setInput(x, "x");
  net.setInput(om, "om");
  const cv::Mat y = net.forward("dcn");
  ASSERT_EQ(y.dims, 4);
  EXPECT_EQ(y.size[0], N);
  EXPECT_EQ(y.size[1], Cout);
  EXPECT_EQ(y.size[2], Ho);
  EXPECT_EQ(y.size[3], Wo);
  sd::DeformConvShape s{Cin, H, W, Cout, 3, 3, stride, 1, 1};
  const std::size_t out_plane = static_cast<std::size_t>(Cout) * Ho * Wo;
  std::vector<float> ref(out_plane);
  for (int n = 0; n < N; ++n) {
    sd::deform_conv2d(s, x.ptr<float>() + static_cast<std::size_t>(n) * Cin * H * W,
                      om.ptr<float>() + static_cast<std::size_t>(n) * 27 * Ho * Wo, w.ptr<float>(), b.ptr<float>(), ref.data());
    for (std::size_t i = 0; i < out_plane; ++i)
      ASSERT_NEAR(y.ptr<float>()[n * out_plane + i], ref[i], 1e-5f * (1.0f + std::abs(ref[i]))) << n << " " << i;
  }
}

TEST(DnnLayer, BadOffsetChannelsAreRefused) {
  sd::register_dnn_layers();
  cv::dnn::Net net;
  net.setInputsNames({"x", "om"});
  cv::dnn::LayerParams lp;
  lp.set("padding", 1);
  std::mt19937 rng(1);
  lp.blobs = {random_blob({2, 3, 3, 3}, rng, 1.0f)};
  const int id = net.addLayer("dcn", "objrecon.DeformConv2d", lp);
  net.connect(0, 0, id, 0);
  net.connect(0, 1, id, 1);
  net.setInput(random_blob({1, 3, 8, 8}, rng, 1.0f), "x");
  net.setInput(random_blob({1, 18, 8, 8}, rng, 1.0f), "om");  // 18, not 27
  EXPECT_THROW((void)net.forward("dcn"), cv::Exception);
}
