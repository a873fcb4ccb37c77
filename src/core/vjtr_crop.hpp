// VJTR's working crop of one instance (mask, raw and working depth, distance to the contour)
// and the local surface fits in inverse depth that recovery and optimisation use.
// Internal to objrecon::core.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/core/vjtr.hpp"

namespace objrecon::detail {

constexpr int kChamferUnit = 3;  // 3-4 chamfer: 3 per axial step, 4 per diagonal step.
constexpr int kFar = std::numeric_limits<int>::max() / 4;

enum State : std::uint8_t { kOutside = 0, kUnknown, kGood, kFixed, kBad };

/// One instance's mask and depth cropped to its box, with the distance to the contour.
struct Crop {
  int u0 = 0, v0 = 0, w = 0, h = 0;
  std::vector<std::uint8_t> state;
  std::vector<float> raw;   ///< Raw depth of mask pixels; 0 = invalid.
  std::vector<float> z;     ///< Working depth (raw, recovered or repaired).
  std::vector<int> dist;    ///< Chamfer distance to the nearest non-mask pixel, kChamferUnit/px.
  std::vector<int> work;    ///< The chamfer pass's buffer (kept for the next crop).
  // Surface mode's buffers (vjtr.cpp), kept for the next crop like `work`.
  std::vector<std::int32_t> comp;
  std::vector<std::size_t> queue, sizes, order;
  std::vector<std::uint8_t> main;
  [[nodiscard]] std::size_t at(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
  }
};

/// Builds the crop of `inst` (its box `b` plus a one-pixel margin inside the image): states,
/// valid raw depth in [min_depth_m, max_depth_m], and the chamfer distance to the contour.
[[nodiscard]] Crop make_crop(const Frame& f, const Instance& inst, const BBox& b, const VjtrParams& p);
/// make_crop into `c`, reusing its buffers.
void make_crop(const Frame& f, const Instance& inst, const BBox& b, const VjtrParams& p, Crop& c);

/// A weighted least-squares fit of inverse depth around a pixel: 1/z = a + b dx + c dy (exact
/// for a plane seen through a pinhole), plus d dx^2 + e dx dy + f dy^2 when `quadratic`
/// (curved surfaces: cans, bottles seen at grazing angles near their silhouettes).
struct SurfaceFit {
  double z = 0;       ///< Predicted depth at the pixel, metres; 0 when no fit.
  double rms = 0;     ///< Weighted residual RMS in depth, metres.
  std::size_t n = 0;  ///< Support used.
  double dzdu = 0, dzdv = 0;  ///< Depth gradient at the pixel, metres per pixel.
};

template <int P>
Eigen::Matrix<double, P, 1> basis(double dx, double dy) {
  Eigen::Matrix<double, P, 1> g;
  g[0] = 1.0;
  g[1] = dx;
  g[2] = dy;
  if constexpr (P == 6) {
    g[3] = dx * dx;
    g[4] = dx * dy;
    g[5] = dy * dy;
  }
  return g;
}

template <int P, typename Accept>
bool solve_fit(const Crop& c, int x0, int y0, int r, Accept accept, SurfaceFit& fit) {
  using Mat = Eigen::Matrix<double, P, P>;
  using Vec = Eigen::Matrix<double, P, 1>;
  Mat A = Mat::Zero();
  Vec rhs = Vec::Zero();
  double sw = 0, swii = 0;
  std::size_t n = 0;
  const int xa = std::max(0, x0 - r), xb = std::min(c.w - 1, x0 + r);
  const int ya = std::max(0, y0 - r), yb = std::min(c.h - 1, y0 + r);
  for (int y = ya; y <= yb; ++y) {
    for (int x = xa; x <= xb; ++x) {
      const std::size_t i = c.at(x, y);
      if (!accept(i)) continue;
      const double dx = x - x0, dy = y - y0;
      const double wgt = 1.0 / (1.0 + dx * dx + dy * dy);
      const double iz = 1.0 / c.z[i];
      const Vec g = basis<P>(dx, dy);
      A.noalias() += wgt * g * g.transpose();
      rhs.noalias() += (wgt * iz) * g;
      sw += wgt;
      swii += wgt * iz * iz;
      ++n;
    }
  }
  fit.n = n;
  if (n < 2 * static_cast<std::size_t>(P)) return false;
  Eigen::LDLT<Mat> ldlt(A);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  const auto d = ldlt.vectorD().cwiseAbs();
  if (d.minCoeff() <= 1e-6 * d.maxCoeff()) return false;  // support too thin for P terms
  const Vec coef = ldlt.solve(rhs);
  if (!(coef[0] > 0)) return false;
  fit.z = 1.0 / coef[0];
  // Weighted residual in inverse depth from the moments (A coef = rhs), to depth by z^2.
  const double res_iz = std::max(0.0, (swii - coef.dot(rhs)) / sw);
  fit.rms = std::sqrt(res_iz) * fit.z * fit.z;
  fit.dzdu = -fit.z * fit.z * coef[1];  // d(1/w) = -dw / w^2
  fit.dzdv = -fit.z * fit.z * coef[2];
  return true;
}

/// Quadratic when asked for and supported, else a plane; no fit (z = 0) when the support is
/// too small or too thin for a plane.
template <typename Accept>
SurfaceFit fit_surface(const Crop& c, int x0, int y0, int r, std::size_t min_support, bool quadratic,
                       Accept accept) {
  SurfaceFit fit;
  if (quadratic && solve_fit<6>(c, x0, y0, r, accept, fit)) return fit;
  if (solve_fit<3>(c, x0, y0, r, accept, fit) && fit.n >= min_support) return fit;
  return SurfaceFit{0, 0, fit.n, 0, 0};
}

}  // namespace objrecon::detail
