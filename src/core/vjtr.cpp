#include "objrecon/core/vjtr.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "objrecon/core/camera.hpp"

namespace objrecon {
namespace {

constexpr int kChamferUnit = 3;  // 3-4 chamfer: 3 per axial step, 4 per diagonal step.
constexpr int kFar = std::numeric_limits<int>::max() / 4;

enum State : std::uint8_t { kOutside = 0, kUnknown, kGood, kFixed, kBad };

/// One instance's mask and depth cropped to its box, with the distance to the contour.
struct Crop {
  int u0 = 0, v0 = 0, w = 0, h = 0;
  std::vector<std::uint8_t> state;
  std::vector<float> raw;   ///< Raw depth; 0 = invalid.
  std::vector<float> z;     ///< Working depth (raw, recovered or repaired).
  std::vector<int> dist;    ///< Chamfer distance to the nearest non-mask pixel, kChamferUnit/px.
  [[nodiscard]] std::size_t at(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
  }
};

/// Chamfer distance inside the crop. Pixels outside the image count as object (the image
/// border is no depth edge); pixels outside the box but inside the image count as background.
void chamfer(Crop& c, int img_w, int img_h) {
  const int W = c.w + 2, H = c.h + 2;
  std::vector<int> d(static_cast<std::size_t>(W) * H);
  auto D = [&](int x, int y) -> int& { return d[static_cast<std::size_t>(y) * W + x]; };
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const int cx = x - 1, cy = y - 1;
      const bool ring = cx < 0 || cy < 0 || cx >= c.w || cy >= c.h;
      if (ring) {
        const int u = c.u0 + cx, v = c.v0 + cy;
        const bool in_image = u >= 0 && v >= 0 && u < img_w && v < img_h;
        D(x, y) = in_image ? 0 : kFar;
      } else {
        D(x, y) = c.state[c.at(cx, cy)] == kOutside ? 0 : kFar;
      }
    }
  }
  for (int y = 1; y < H - 1; ++y)
    for (int x = 1; x < W - 1; ++x) {
      int& v = D(x, y);
      v = std::min({v, D(x - 1, y) + 3, D(x, y - 1) + 3, D(x - 1, y - 1) + 4, D(x + 1, y - 1) + 4});
    }
  for (int y = H - 2; y >= 1; --y)
    for (int x = W - 2; x >= 1; --x) {
      int& v = D(x, y);
      v = std::min({v, D(x + 1, y) + 3, D(x, y + 1) + 3, D(x + 1, y + 1) + 4, D(x - 1, y + 1) + 4});
    }
  c.dist.assign(c.state.size(), 0);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) c.dist[c.at(x, y)] = D(x + 1, y + 1);
}

Crop make_crop(const Frame& f, const Instance& inst, const BBox& b, const VjtrParams& p) {
  Crop c;
  c.u0 = b.u0;
  c.v0 = b.v0;
  c.w = b.width();
  c.h = b.height();
  const std::size_t n = static_cast<std::size_t>(c.w) * c.h;
  c.state.assign(n, kOutside);
  c.raw.assign(n, 0.0f);
  for (int y = 0; y < c.h; ++y) {
    for (int x = 0; x < c.w; ++x) {
      const int u = c.u0 + x, v = c.v0 + y;
      if (!inst.mask.at(u, v)) continue;
      c.state[c.at(x, y)] = kUnknown;
      const float z = f.depth.at(u, v);
      if (std::isfinite(z) && z >= p.min_depth_m && z <= p.max_depth_m) c.raw[c.at(x, y)] = z;
    }
  }
  c.z = c.raw;
  chamfer(c, f.depth.width, f.depth.height);
  return c;
}

/// A weighted least-squares fit of inverse depth 1/z = a + b dx + c dy (exact for a plane
/// seen through a pinhole) around a pixel. Returns the depth predicted at the pixel, or 0.
struct SurfaceFit {
  double z = 0;       ///< Predicted depth, metres; 0 when no fit.
  double rms = 0;     ///< Residual RMS in depth, metres.
  std::size_t n = 0;  ///< Support used.
};

template <typename Accept>
SurfaceFit fit_surface(const Crop& c, int x0, int y0, int r, std::size_t min_support, Accept accept) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double sw = 0, swz = 0;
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
      const Eigen::Vector3d g(1.0, dx, dy);
      A.noalias() += wgt * g * g.transpose();
      rhs += wgt * iz * g;
      sw += wgt;
      swz += wgt * c.z[i];
      ++n;
    }
  }
  SurfaceFit fit;
  fit.n = n;
  if (n < min_support) return fit;
  Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
  Eigen::Vector3d coef;
  const bool ok = ldlt.info() == Eigen::Success && ldlt.isPositive() &&
                  std::fabs(ldlt.vectorD().minCoeff()) > 1e-9 * std::fabs(ldlt.vectorD().maxCoeff());
  if (ok) coef = ldlt.solve(rhs);
  if (!ok || !(coef[0] > 0)) {
    fit.z = swz / sw;  // degenerate (collinear) support: weighted mean
  } else {
    fit.z = 1.0 / coef[0];
  }
  // Residual RMS in depth units.
  double se = 0, sws = 0;
  for (int y = ya; y <= yb; ++y) {
    for (int x = xa; x <= xb; ++x) {
      const std::size_t i = c.at(x, y);
      if (!accept(i)) continue;
      const double dx = x - x0, dy = y - y0;
      const double wgt = 1.0 / (1.0 + dx * dx + dy * dy);
      const double pz = ok && coef[0] > 0 ? 1.0 / (coef[0] + coef[1] * dx + coef[2] * dy) : fit.z;
      se += wgt * (pz - c.z[i]) * (pz - c.z[i]);
      sws += wgt;
    }
  }
  fit.rms = std::sqrt(se / sws);
  return fit;
}

double tolerance(const VjtrParams& p, double z, double rms) {
  return p.tol_abs_m + p.tol_sigma * p.noise_coeff * z * z + 2.0 * rms;
}

/// Median of the valid raw depths of mask pixels in the (2r+1)^2 window, or 0.
float window_median(const Crop& c, int x0, int y0, int r, std::vector<float>& buf) {
  buf.clear();
  for (int y = std::max(0, y0 - r); y <= std::min(c.h - 1, y0 + r); ++y)
    for (int x = std::max(0, x0 - r); x <= std::min(c.w - 1, x0 + r); ++x) {
      const std::size_t i = c.at(x, y);
      if (c.state[i] != kOutside && c.raw[i] > 0) buf.push_back(c.raw[i]);
    }
  if (buf.empty()) return 0.0f;
  const auto mid = buf.begin() + static_cast<std::ptrdiff_t>(buf.size() / 2);
  std::nth_element(buf.begin(), mid, buf.end());
  return *mid;
}

/// Surface mode: classify and repair the crop's depth (Sec. 2.3: recovery and optimisation).
void optimise_surface(Crop& c, const std::vector<std::uint32_t>& selected, const VjtrParams& p) {
  const int band = p.band_px * kChamferUnit;
  const int ring = (p.band_px + p.support_radius + 1) * kChamferUnit;
  std::vector<float> buf;
  std::vector<std::uint8_t> is_sel(c.state.size(), 0);
  for (auto s : selected) {
    const int x = static_cast<int>(s % static_cast<std::uint32_t>(c.w));
    const int y = static_cast<int>(s / static_cast<std::uint32_t>(c.w));
    is_sel[c.at(x, y)] = 1;
  }
  // 1. Interior: raw depth is trusted unless it disagrees with its 5x5 median (speckle).
  //    Only the pixels that are reconstructed or that support the band are checked.
  for (int y = 0; y < c.h; ++y) {
    for (int x = 0; x < c.w; ++x) {
      const std::size_t i = c.at(x, y);
      if (c.state[i] == kOutside || c.dist[i] <= band) continue;
      if (c.raw[i] <= 0) continue;  // a hole, filled in step 3
      if (is_sel[i] || c.dist[i] <= ring) {
        const float med = window_median(c, x, y, 2, buf);
        c.state[i] = std::fabs(c.raw[i] - med) <= tolerance(p, med, 0.0) ? kGood : kUnknown;
      } else {
        c.state[i] = kGood;
      }
    }
  }
  // 2. Band: from the inside out, each pixel is checked against the surface fitted to the
  //    accepted pixels that lie strictly further inside.
  std::vector<std::size_t> band_px;
  for (std::size_t i = 0; i < c.state.size(); ++i)
    if (c.state[i] != kOutside && c.dist[i] <= band) band_px.push_back(i);
  std::sort(band_px.begin(), band_px.end(),
            [&](std::size_t a, std::size_t b) { return c.dist[a] > c.dist[b] || (c.dist[a] == c.dist[b] && a < b); });
  for (std::size_t i : band_px) {
    const int x = static_cast<int>(i % static_cast<std::size_t>(c.w));
    const int y = static_cast<int>(i / static_cast<std::size_t>(c.w));
    const int di = c.dist[i];
    const auto fit = fit_surface(c, x, y, p.support_radius, p.min_support, [&](std::size_t j) {
      return (c.state[j] == kGood || c.state[j] == kFixed) && c.dist[j] > di;
    });
    if (fit.z <= 0) {
      c.state[i] = kBad;  // no support from the inside: unverifiable, dropped
      continue;
    }
    if (c.raw[i] > 0 && std::fabs(c.raw[i] - fit.z) <= tolerance(p, fit.z, fit.rms)) {
      c.state[i] = kGood;
    } else {
      c.z[i] = static_cast<float>(fit.z);
      c.state[i] = kFixed;
    }
  }
  // 3. Interior holes and speckles that are reconstructed: fill from accepted neighbours in
  //    growing windows (depth recovery, the paper's "5x5 average information" generalised).
  for (auto s : selected) {
    const int x = static_cast<int>(s % static_cast<std::uint32_t>(c.w));
    const int y = static_cast<int>(s / static_cast<std::uint32_t>(c.w));
    const std::size_t i = c.at(x, y);
    if (c.state[i] != kUnknown) continue;
    c.state[i] = kBad;
    for (int r = 2; r <= p.max_fill_radius; r *= 2) {
      const auto fit = fit_surface(c, x, y, r, p.min_support, [&](std::size_t j) {
        return c.state[j] == kGood;
      });
      if (fit.z > 0) {
        c.z[i] = static_cast<float>(fit.z);
        c.state[i] = kFixed;
        break;
      }
    }
  }
}

/// Recover mode: fill holes with the mean of valid mask depths in the (2r+1)^2 window.
void recover_mean(Crop& c, const std::vector<std::uint32_t>& selected, int r) {
  for (auto s : selected) {
    const int x0 = static_cast<int>(s % static_cast<std::uint32_t>(c.w));
    const int y0 = static_cast<int>(s / static_cast<std::uint32_t>(c.w));
    const std::size_t i = c.at(x0, y0);
    if (c.raw[i] > 0) {
      c.state[i] = kGood;
      continue;
    }
    double sum = 0;
    int n = 0;
    for (int y = std::max(0, y0 - r); y <= std::min(c.h - 1, y0 + r); ++y)
      for (int x = std::max(0, x0 - r); x <= std::min(c.w - 1, x0 + r); ++x) {
        const std::size_t j = c.at(x, y);
        if (c.state[j] != kOutside && c.raw[j] > 0) {
          sum += c.raw[j];
          ++n;
        }
      }
    if (n > 0) {
      c.z[i] = static_cast<float>(sum / n);
      c.state[i] = kFixed;
    } else {
      c.state[i] = kBad;
    }
  }
}

}  // namespace

PointSelection parse_point_selection(const std::string& s) {
  if (s == "stride") return PointSelection::Stride;
  if (s == "contour") return PointSelection::Contour;
  if (s == "all") return PointSelection::All;
  throw std::invalid_argument("unknown point selection '" + s + "' (expected stride, contour or all)");
}

std::string to_string(PointSelection s) {
  switch (s) {
    case PointSelection::Stride: return "stride";
    case PointSelection::Contour: return "contour";
    case PointSelection::All: return "all";
  }
  return "?";
}

DepthMode parse_depth_mode(const std::string& s) {
  if (s == "raw") return DepthMode::Raw;
  if (s == "recover") return DepthMode::Recover;
  if (s == "surface") return DepthMode::Surface;
  throw std::invalid_argument("unknown depth mode '" + s + "' (expected raw, recover or surface)");
}

std::string to_string(DepthMode m) {
  switch (m) {
    case DepthMode::Raw: return "raw";
    case DepthMode::Recover: return "recover";
    case DepthMode::Surface: return "surface";
  }
  return "?";
}

void VjtrParams::validate() const {
  if (stride < 1) throw std::invalid_argument("vjtr: stride must be >= 1");
  if (recovery_radius < 0 || band_px < 0 || support_radius < 1 || max_fill_radius < 2)
    throw std::invalid_argument("vjtr: radii must be recovery >= 0, band >= 0, support >= 1, fill >= 2");
  if (min_support < 3) throw std::invalid_argument("vjtr: min_support must be >= 3");
  const double vals[] = {tol_abs_m, tol_sigma, noise_coeff, min_depth_m, max_depth_m};
  for (double v : vals)
    if (!std::isfinite(v) || v < 0) throw std::invalid_argument("vjtr: tolerances and depth range must be finite and >= 0");
  if (!(max_depth_m > min_depth_m)) throw std::invalid_argument("vjtr: max_depth_m must exceed min_depth_m");
}

int stride_lattice_offset(int stride) {
  if (stride <= 1) return 0;
  int best_a = 0;
  long best = -1;
  for (int a = 0; a < stride; ++a) {
    // Shortest non-zero vector of the lattice {(u, v) : u + a v = 0 mod stride}.
    long shortest = std::numeric_limits<long>::max();
    for (int v = 0; v <= stride; ++v)
      for (int u = -stride; u <= stride; ++u) {
        if (u == 0 && v == 0) continue;
        if (((u + a * v) % stride + stride) % stride != 0) continue;
        shortest = std::min(shortest, static_cast<long>(u) * u + static_cast<long>(v) * v);
      }
    if (shortest > best) {
      best = shortest;
      best_a = a;
    }
  }
  return best_a;
}

std::vector<std::uint32_t> select_points(const MaskImage& mask, const BBox& box,
                                         PointSelection selection, int stride) {
  std::vector<std::uint32_t> out;
  const int a = stride_lattice_offset(stride);
  const int bw = box.width();
  for (int v = box.v0; v < box.v1; ++v) {
    for (int u = box.u0; u < box.u1; ++u) {
      if (!mask.at(u, v)) continue;
      bool take = true;
      if (selection == PointSelection::Stride) {
        take = (u + a * v) % stride == 0;
      } else if (selection == PointSelection::Contour) {
        take = false;  // a mask pixel with a 4-neighbour outside the mask (inside the image)
        const int du[] = {1, -1, 0, 0}, dv[] = {0, 0, 1, -1};
        for (int k = 0; k < 4 && !take; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          take = mask.inside(uu, vv) && !mask.at(uu, vv);
        }
      }
      if (take) out.push_back(static_cast<std::uint32_t>((v - box.v0) * bw + (u - box.u0)));
    }
  }
  return out;
}

VjtrResult vjtr(const Frame& frame, const Instance& instance, std::uint16_t instance_id,
                const VjtrParams& p) {
  if (!frame.depth.same_size(frame.color) || !instance.mask.same_size(frame.depth))
    throw std::invalid_argument("vjtr: colour, depth and mask must have the same size");
  VjtrResult res;
  const BBox box = mask_bbox(instance.mask);
  if (box.empty()) return res;
  Crop c = make_crop(frame, instance, box, p);
  for (auto s : c.state) res.w += s != kOutside;
  const std::vector<std::uint32_t> selected = select_points(instance.mask, box, p.selection, p.stride);
  res.k = selected.size();

  switch (p.depth) {
    case DepthMode::Raw:
      for (auto s : selected) c.state[s] = c.raw[s] > 0 ? kGood : kBad;
      break;
    case DepthMode::Recover: recover_mean(c, selected, p.recovery_radius); break;
    case DepthMode::Surface: optimise_surface(c, selected, p); break;
  }

  // Depth fusion: W = M^{-1} I (Eq. 5-6) with the optimised depth, colour from RGB'.
  res.points.reserve(selected.size());
  res.source.reserve(selected.size());
  const auto cls = static_cast<std::uint16_t>(std::max(0, instance.class_id));
  for (auto s : selected) {
    const std::size_t i = s;
    if (c.state[i] != kGood && c.state[i] != kFixed) {
      ++res.unresolved;
      continue;
    }
    const int u = c.u0 + static_cast<int>(s % static_cast<std::uint32_t>(c.w));
    const int v = c.v0 + static_cast<int>(s / static_cast<std::uint32_t>(c.w));
    ObjectPoint op;
    op.p = backproject(frame.intrinsics, u, v, c.z[i]).cast<float>();
    op.color = frame.color.at(u, v);
    op.u = static_cast<std::uint16_t>(u);
    op.v = static_cast<std::uint16_t>(v);
    op.instance = instance_id;
    op.class_id = cls;
    DepthSource src = DepthSource::Raw;
    if (c.state[i] == kFixed) src = c.raw[i] > 0 ? DepthSource::Repaired : DepthSource::Recovered;
    res.recovered += src == DepthSource::Recovered;
    res.repaired += src == DepthSource::Repaired;
    res.points.push_back(op);
    res.source.push_back(src);
  }
  return res;
}

}  // namespace objrecon
