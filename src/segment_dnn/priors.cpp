#include "objrecon/segment_dnn/priors.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace objrecon::segment_dnn {

void PriorParams::validate() const {
  if (levels.empty()) throw std::invalid_argument("PriorParams.levels: empty");
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const auto& lv = levels[l];
    const std::string at = "PriorParams.levels[" + std::to_string(l) + "]";
    if (lv.conv_h <= 0 || lv.conv_w <= 0) throw std::invalid_argument(at + ".conv_h/conv_w: must be > 0");
    if (lv.scales.empty()) throw std::invalid_argument(at + ".scales: empty");
    for (double s : lv.scales) {
      if (!(s > 0) || !std::isfinite(s)) throw std::invalid_argument(at + ".scales: must be finite and > 0");
    }
  }
  if (aspect_ratios.empty()) throw std::invalid_argument("PriorParams.aspect_ratios: empty");
  for (double a : aspect_ratios) {
    if (!(a > 0) || !std::isfinite(a)) throw std::invalid_argument("PriorParams.aspect_ratios: must be finite and > 0");
  }
  if (!(max_size > 0) || !std::isfinite(max_size)) throw std::invalid_argument("PriorParams.max_size: must be > 0");
}

std::size_t PriorParams::count() const {
  std::size_t n = 0;
  for (const auto& lv : levels) {
    n += static_cast<std::size_t>(lv.conv_h) * static_cast<std::size_t>(lv.conv_w) * lv.scales.size() *
         aspect_ratios.size();
  }
  return n;
}

std::vector<Prior> make_priors(const PriorParams& params) {
  params.validate();
  std::vector<Prior> out;
  out.reserve(params.count());
  for (const auto& lv : params.levels) {
    for (int j = 0; j < lv.conv_h; ++j) {
      for (int i = 0; i < lv.conv_w; ++i) {
        const double x = (i + 0.5) / lv.conv_w;
        const double y = (j + 0.5) / lv.conv_h;
        for (double scale : lv.scales) {
          for (double ar : params.aspect_ratios) {
            const double r = std::sqrt(ar);
            out.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(scale * r / params.max_size),
                           static_cast<float>(scale / r / params.max_size)});
          }
        }
      }
    }
  }
  return out;
}

}  // namespace objrecon::segment_dnn
