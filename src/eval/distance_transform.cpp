#include "objrecon/eval/distance_transform.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace objrecon::eval {

namespace {

constexpr double kFar = 1e20;  // squared distance standing in for "no feature"

/// In-place 1D squared distance transform of f (n samples with stride): the lower envelope
/// of the parabolas (x - q)^2 + f(q).
void edt_1d(double* f, int n, std::size_t stride, std::vector<double>& d, std::vector<int>& v,
            std::vector<double>& z) {
  d.resize(n);
  v.resize(n);
  z.resize(static_cast<std::size_t>(n) + 1);
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  auto fq = [&](int q) { return f[static_cast<std::size_t>(q) * stride]; };
  auto meet = [&](int q, int p) {  // abscissa where the parabolas of q and p intersect
    return ((fq(q) + static_cast<double>(q) * q) - (fq(p) + static_cast<double>(p) * p)) / (2.0 * (q - p));
  };
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) s = meet(q, v[--k]);  // z[0] = -inf stops the loop
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dx = q - v[k];
    d[q] = dx * dx + fq(v[k]);
  }
  for (int q = 0; q < n; ++q) f[static_cast<std::size_t>(q) * stride] = d[q];
}

}  // namespace

Image<float> distance_transform(const MaskImage& mask) {
  Image<float> out(mask.width, mask.height, std::numeric_limits<float>::infinity());
  if (mask.empty()) return out;
  std::vector<double> g(mask.size());
  bool any = false;
  for (std::size_t i = 0; i < g.size(); ++i) {
    g[i] = mask.data[i] ? 0.0 : kFar;
    any = any || mask.data[i];
  }
  if (!any) return out;
  std::vector<double> d, z;
  std::vector<int> v;
  const auto w = static_cast<std::size_t>(mask.width);
  for (int u = 0; u < mask.width; ++u) edt_1d(g.data() + u, mask.height, w, d, v, z);  // columns
  for (int r = 0; r < mask.height; ++r) edt_1d(g.data() + r * w, mask.width, 1, d, v, z);  // rows
  for (std::size_t i = 0; i < g.size(); ++i) {
    out.data[i] = g[i] >= kFar / 2 ? std::numeric_limits<float>::infinity()
                                   : static_cast<float>(std::sqrt(g[i]));
  }
  return out;
}

MaskImage mask_contour(const MaskImage& mask) {
  MaskImage c(mask.width, mask.height, 0);
  auto off = [&](int u, int v) { return mask.inside(u, v) && mask.at(u, v) == 0; };
  for (int v = 0; v < mask.height; ++v) {
    for (int u = 0; u < mask.width; ++u) {
      if (mask.at(u, v) && (off(u - 1, v) || off(u + 1, v) || off(u, v - 1) || off(u, v + 1))) c.at(u, v) = 1;
    }
  }
  return c;
}

MaskImage contour_band(const MaskImage& mask, double radius) {
  if (!(radius >= 0) || !std::isfinite(radius)) {
    throw std::invalid_argument("contour_band: radius must be finite and >= 0, got " + std::to_string(radius));
  }
  const Image<float> dt = distance_transform(mask_contour(mask));
  MaskImage band(mask.width, mask.height, 0);
  for (std::size_t i = 0; i < band.size(); ++i) band.data[i] = static_cast<double>(dt.data[i]) <= radius ? 1 : 0;
  return band;
}

}  // namespace objrecon::eval
