#include "objrecon/segment_dnn/preprocess.hpp"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace objrecon::segment_dnn {

void PreprocessParams::validate() const {
  if (width <= 0 || height <= 0) throw std::invalid_argument("PreprocessParams.width/height: must be > 0");
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(mean_bgr[static_cast<std::size_t>(c)]))
      throw std::invalid_argument("PreprocessParams.mean_bgr: must be finite");
    if (!(std_bgr[static_cast<std::size_t>(c)] > 0) || !std::isfinite(std_bgr[static_cast<std::size_t>(c)]))
      throw std::invalid_argument("PreprocessParams.std_bgr: must be finite and > 0");
  }
}

std::vector<float> make_input_blob(const ColorImage& rgb, const PreprocessParams& p) {
  p.validate();
  if (rgb.empty() || rgb.size() != static_cast<std::size_t>(rgb.width) * rgb.height)
    throw std::invalid_argument("make_input_blob: empty or inconsistent colour image");
  static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed");
  const cv::Mat src(rgb.height, rgb.width, CV_8UC3, const_cast<Rgb8*>(rgb.data.data()));
  cv::Mat f, resized;
  src.convertTo(f, CV_32FC3);
  cv::resize(f, resized, cv::Size(p.width, p.height), 0, 0, cv::INTER_LINEAR);
  const std::size_t plane = static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height);
  std::vector<float> blob(3 * plane);
  // Source channels are R, G, B; BGR channel b is source channel 2 - b.
  float* planes[3];
  for (int b = 0; b < 3; ++b) {
    const int dst_plane = p.rgb ? 2 - b : b;
    planes[b] = blob.data() + static_cast<std::size_t>(dst_plane) * plane;
  }
  const float m[3] = {p.mean_bgr[0], p.mean_bgr[1], p.mean_bgr[2]};
  const float s[3] = {p.std_bgr[0], p.std_bgr[1], p.std_bgr[2]};
  std::size_t i = 0;
  for (int y = 0; y < p.height; ++y) {
    const float* row = resized.ptr<float>(y);
    for (int x = 0; x < p.width; ++x, ++i) {
      for (int b = 0; b < 3; ++b) planes[b][i] = (row[3 * x + (2 - b)] - m[b]) / s[b];
    }
  }
  return blob;
}

}  // namespace objrecon::segment_dnn
