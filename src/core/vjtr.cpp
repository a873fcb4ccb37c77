#include "objrecon/core/vjtr.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "objrecon/core/camera.hpp"
#include "vjtr_crop.hpp"

namespace objrecon {
namespace {

using namespace detail;  // the crop and its surface fits (vjtr_crop.hpp)

double tolerance(const VjtrParams& p, double z, double rms) {
  return p.tol_abs_m + p.tol_sigma * p.noise_coeff * z * z + rms;
}

/// The object's own surface as the sensor saw it: the valid mask pixels, split into sets
/// connected without a depth jump. Background or occluder depth that bleeds across the
/// contour forms small sets along it, and speckle forms tiny ones; the largest set and every
/// set of at least min_part_fraction of its size are kept, so that concave objects (a mug's
/// inside) keep their separate surfaces.
/// The result goes to c.main (1 = on a kept surface); the crop's buffers are reused.
void main_surface(Crop& c, const VjtrParams& p) {
  const std::size_t n = c.state.size();
  std::vector<std::int32_t>& comp = c.comp;
  comp.assign(n, -1);
  std::vector<std::size_t>& queue = c.queue;
  std::vector<std::size_t>& sizes = c.sizes;
  queue.clear();
  sizes.clear();
  queue.reserve(n);
  for (std::size_t s = 0; s < n; ++s) {
    if (c.state[s] == kOutside || c.raw[s] <= 0 || comp[s] >= 0) continue;
    const auto label = static_cast<std::int32_t>(sizes.size());
    queue.clear();
    queue.push_back(s);
    comp[s] = label;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t i = queue[q];
      const int x = static_cast<int>(i % static_cast<std::size_t>(c.w));
      const int y = static_cast<int>(i / static_cast<std::size_t>(c.w));
      const float zi = c.raw[i];
      const double jump = p.jump_abs_m + p.jump_coeff * zi * zi;
      const int nx[] = {x - 1, x + 1, x, x}, ny[] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= c.w || ny[k] >= c.h) continue;
        const std::size_t j = c.at(nx[k], ny[k]);
        if (comp[j] >= 0 || c.state[j] == kOutside || c.raw[j] <= 0) continue;
        if (std::fabs(c.raw[j] - zi) > jump) continue;
        comp[j] = label;
        queue.push_back(j);
      }
    }
    sizes.push_back(queue.size());
  }
  std::vector<std::uint8_t>& in = c.main;
  in.assign(n, 0);
  if (sizes.empty()) return;
  const std::size_t largest = *std::max_element(sizes.begin(), sizes.end());
  const auto min_size = std::max<double>(static_cast<double>(p.min_surface_px),
                                         p.min_part_fraction * static_cast<double>(largest));
  for (std::size_t i = 0; i < n; ++i) {
    if (comp[i] < 0) continue;
    const std::size_t sz = sizes[static_cast<std::size_t>(comp[i])];
    in[i] = sz == largest || static_cast<double>(sz) >= min_size;
  }
}

/// Surface mode: classify and repair the crop's depth (Sec. 2.3: recovery and optimisation).
void optimise_surface(Crop& c, const std::vector<std::uint32_t>& selected, const VjtrParams& p) {
  // 1. The main surface is trusted, except near the contour (below).
  main_surface(c, p);
  const std::vector<std::uint8_t>& main = c.main;
  for (std::size_t i = 0; i < c.state.size(); ++i)
    if (c.state[i] != kOutside) c.state[i] = main[i] ? kGood : kUnknown;
  // 2. Near the contour, from the inside out, each main-surface pixel is checked against the
  //    surface fitted to accepted pixels strictly further inside; mixed pixels fail.
  const int band = p.band_px * kChamferUnit;
  std::vector<std::size_t>& order = c.order;
  order.clear();
  for (std::size_t i = 0; i < c.state.size(); ++i)
    if (c.state[i] == kGood && c.dist[i] <= band) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return c.dist[a] > c.dist[b] || (c.dist[a] == c.dist[b] && a < b);
  });
  for (std::size_t i : order) {
    const int x = static_cast<int>(i % static_cast<std::size_t>(c.w));
    const int y = static_cast<int>(i / static_cast<std::size_t>(c.w));
    const int di = c.dist[i];
    const auto fit = fit_surface(c, x, y, p.support_radius, p.min_support, p.quadratic, [&](std::size_t j) {
      return c.state[j] == kGood && c.dist[j] > di;
    });
    if (fit.z > 0 && std::fabs(c.raw[i] - fit.z) > tolerance(p, fit.z, fit.rms)) c.state[i] = kUnknown;
  }
  // 3. Every other selected pixel (holes, bled-in depth, mixed pixels) is filled from the
  //    accepted surface around it, in windows growing up to max_fill_radius (depth recovery;
  //    the paper's "5x5 average information", made a local surface fit). Raw depth that
  //    agrees with the fit is kept; pixels with no surface within reach are dropped.
  for (auto s : selected) {
    if (c.state[s] != kUnknown) continue;
    const int x = static_cast<int>(s % static_cast<std::uint32_t>(c.w));
    const int y = static_cast<int>(s / static_cast<std::uint32_t>(c.w));
    SurfaceFit fit;
    for (int r = p.support_radius; fit.z <= 0; r *= 2) {
      fit = fit_surface(c, x, y, std::min(r, p.max_fill_radius), p.min_support, p.quadratic,
                        [&](std::size_t j) { return c.state[j] == kGood; });
      if (r >= p.max_fill_radius) break;
    }
    if (fit.z <= 0) {
      c.state[s] = kBad;
      continue;
    }
    const bool agrees = c.raw[s] > 0 && std::fabs(c.raw[s] - fit.z) <= tolerance(p, fit.z, fit.rms);
    c.z[s] = agrees ? c.raw[s] : static_cast<float>(fit.z);
    c.state[s] = kFixed;
  }
  for (auto& st : c.state)
    if (st == kUnknown) st = kBad;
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

/// Learned mode: depth fusion of raw depth and the estimate (Eq. (8)-(9) with K learned).
/// Raw depth that agrees with the estimate is kept; otherwise the estimate replaces it.
/// Returns the number of points dropped for low confidence (state kBad, `low` set).
std::size_t fuse_learned(Crop& c, const std::vector<std::uint32_t>& selected, const DepthEstimate& e,
                         const VjtrParams& p, std::vector<std::uint8_t>& low) {
  std::size_t dropped = 0;
  for (auto s : selected) {
    const int u = c.u0 + static_cast<int>(s % static_cast<std::uint32_t>(c.w));
    const int v = c.v0 + static_cast<int>(s / static_cast<std::uint32_t>(c.w));
    if (e.empty()) {
      c.state[s] = kBad;
      if (p.depth == DepthMode::Hybrid) {  // no estimate: all to the surface
        low[s] = 1;
        ++dropped;
      }
      continue;
    }
    const auto [z, conf] = e.sample(u, v);
    if (!(conf >= p.min_confidence) || !(z > 0) || !std::isfinite(z)) {
      c.state[s] = kBad;
      low[s] = 1;
      ++dropped;
      continue;
    }
    if (c.raw[s] > 0 && std::fabs(c.raw[s] - z) <= tolerance(p, z, 0.0)) {
      c.state[s] = kGood;
    } else {
      c.z[s] = z;
      c.state[s] = kFixed;
    }
  }
  return dropped;
}

/// Hybrid mode, after fuse_learned: Surface mode's recovery and optimisation of the points
/// `todo`, on a copy of the crop, so that the surface classification does not change what the
/// learned points see. Learned first: `todo` are the low-confidence points; surface first: all
/// selected points. Those the surface resolves take its depth and leave `low`; returns how many.
/// Surface first also takes the surface's classification of the unselected pixels, so that the
/// edge rules' surface fits see what they see in Surface mode.
std::size_t surface_fallback(Crop& c, const std::vector<std::uint32_t>& todo, const VjtrParams& p,
                             std::vector<std::uint8_t>& low) {
  Crop g = c;
  for (auto& st : g.state)
    if (st != kOutside) st = kUnknown;
  g.z = g.raw;
  optimise_surface(g, todo, p);
  if (p.hybrid_primary == HybridPrimary::Surface) {
    std::vector<std::uint8_t> selected(c.state.size(), 0);
    for (auto s : todo) selected[s] = 1;
    for (std::size_t i = 0; i < c.state.size(); ++i)
      if (!selected[i]) c.state[i] = g.state[i], c.z[i] = g.z[i];
  }
  std::size_t n = 0;
  for (auto s : todo) {
    if (g.state[s] != kGood && g.state[s] != kFixed) continue;  // learned's result stays
    c.z[s] = g.z[s];
    c.state[s] = g.state[s];
    low[s] = 0;
    ++n;
  }
  return n;
}

}  // namespace

HybridPrimary parse_hybrid_primary(const std::string& s) {
  if (s == "learned") return HybridPrimary::Learned;
  if (s == "surface") return HybridPrimary::Surface;
  throw std::invalid_argument("unknown hybrid primary '" + s + "' (expected learned or surface)");
}

std::string to_string(HybridPrimary h) { return h == HybridPrimary::Surface ? "surface" : "learned"; }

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
  if (s == "learned") return DepthMode::Learned;
  if (s == "hybrid") return DepthMode::Hybrid;
  throw std::invalid_argument("unknown depth mode '" + s + "' (expected raw, recover, surface, learned or hybrid)");
}

std::string to_string(DepthMode m) {
  switch (m) {
    case DepthMode::Raw: return "raw";
    case DepthMode::Recover: return "recover";
    case DepthMode::Surface: return "surface";
    case DepthMode::Learned: return "learned";
    case DepthMode::Hybrid: return "hybrid";
  }
  return "?";
}

void VjtrParams::validate() const {
  if (stride < 1) throw std::invalid_argument("vjtr: stride must be >= 1");
  if (recovery_radius < 0 || band_px < 0 || support_radius < 1 || max_fill_radius < 2)
    throw std::invalid_argument("vjtr: radii must be recovery >= 0, band >= 0, support >= 1, fill >= 2");
  if (!(jump_abs_m > 0) || !(jump_coeff >= 0) || !std::isfinite(jump_abs_m + jump_coeff))
    throw std::invalid_argument("vjtr: jump_abs_m must be > 0 and jump_coeff >= 0");
  if (min_support < 3) throw std::invalid_argument("vjtr: min_support must be >= 3");
  if (!(grazing_rms_factor >= 0) || !(max_tilt_deg > 0 && max_tilt_deg <= 90))
    throw std::invalid_argument("vjtr: grazing_rms_factor must be >= 0 and max_tilt_deg in (0, 90]");
  const double vals[] = {tol_abs_m, tol_sigma, noise_coeff, min_depth_m, max_depth_m};
  for (double v : vals)
    if (!std::isfinite(v) || v < 0) throw std::invalid_argument("vjtr: tolerances and depth range must be finite and >= 0");
  if (!(min_confidence >= 0 && min_confidence <= 1)) throw std::invalid_argument("vjtr: min_confidence must be in [0, 1]");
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
  select_points_into(mask, box, selection, stride, out);
  return out;
}

void select_points_into(const MaskImage& mask, const BBox& box, PointSelection selection, int stride,
                        std::vector<std::uint32_t>& out) {
  out.clear();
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
}

struct VjtrWorkspace::Impl {
  Crop crop;
  std::vector<std::uint32_t> selected, todo;
  std::vector<std::uint8_t> low;
};

VjtrWorkspace::VjtrWorkspace() : impl_(std::make_unique<Impl>()) {}
VjtrWorkspace::~VjtrWorkspace() = default;
VjtrWorkspace::VjtrWorkspace(VjtrWorkspace&&) noexcept = default;
VjtrWorkspace& VjtrWorkspace::operator=(VjtrWorkspace&&) noexcept = default;

VjtrResult vjtr(const Frame& frame, const Instance& instance, std::uint16_t instance_id,
                const VjtrParams& p, const DepthEstimate* estimate) {
  VjtrWorkspace ws;
  VjtrResult res;
  vjtr(frame, instance, instance_id, p, estimate, ws, res);
  return res;
}

void vjtr(const Frame& frame, const Instance& instance, std::uint16_t instance_id, const VjtrParams& p,
          const DepthEstimate* estimate, VjtrWorkspace& workspace, VjtrResult& res) {
  if (!frame.depth.same_size(frame.color) || !instance.mask.same_size(frame.depth))
    throw std::invalid_argument("vjtr: colour, depth and mask must have the same size");
  if (uses_estimate(p.depth) && estimate == nullptr)
    throw std::invalid_argument("vjtr: depth mode '" + to_string(p.depth) +
                                "' needs a depth estimate (a learned VJTR model)");
  {  // a fresh result, keeping the point buffers' capacity
    std::vector<ObjectPoint> points = std::move(res.points);
    std::vector<DepthSource> source = std::move(res.source);
    points.clear();
    source.clear();
    res = VjtrResult{};
    res.points = std::move(points);
    res.source = std::move(source);
  }
  const BBox box = instance.box.empty() ? mask_bbox(instance.mask) : instance.box;  // tight box
  if (box.empty()) return;
  VjtrWorkspace::Impl& ws = workspace.impl();
  Crop& c = ws.crop;
  make_crop(frame, instance, box, p, c);
  for (auto s : c.state) res.w += s != kOutside;
  // The 2DM: selected pixels, as crop indices.
  std::vector<std::uint32_t>& selected = ws.selected;
  select_points_into(instance.mask, box, p.selection, p.stride, selected);
  const auto bw = static_cast<std::uint32_t>(box.width());
  for (auto& s : selected) {
    const int x = static_cast<int>(s % bw) + box.u0 - c.u0;
    const int y = static_cast<int>(s / bw) + box.v0 - c.v0;
    s = static_cast<std::uint32_t>(c.at(x, y));
  }
  res.k = selected.size();

  switch (p.depth) {
    case DepthMode::Raw:
      for (auto s : selected) c.state[s] = c.raw[s] > 0 ? kGood : kBad;
      break;
    case DepthMode::Recover: recover_mean(c, selected, p.recovery_radius); break;
    case DepthMode::Surface: optimise_surface(c, selected, p); break;
    case DepthMode::Learned:
    case DepthMode::Hybrid: break;
  }
  std::vector<std::uint8_t>& low = ws.low;
  low.clear();
  if (uses_estimate(p.depth)) {
    low.assign(c.state.size(), 0);
    res.low_confidence = fuse_learned(c, selected, *estimate, p, low);
    if (p.depth == DepthMode::Hybrid) {
      std::vector<std::uint32_t>& todo = ws.todo;
      todo.clear();
      const bool surface_first = p.hybrid_primary == HybridPrimary::Surface;
      for (auto s : selected)
        if (surface_first || low[s]) todo.push_back(s);
      if (!todo.empty()) {
        std::size_t unsure_before = 0, unsure_after = 0;
        for (auto s : todo) unsure_before += low[s];
        res.surface_fallback = surface_fallback(c, todo, p, low);
        for (auto s : todo) unsure_after += low[s];
        res.low_confidence -= unsure_before - unsure_after;
      }
    }
  }

  // Depth fusion: W = M^{-1} I (Eq. 5-6) with the optimised depth, colour from RGB'.
  res.points.reserve(selected.size());
  res.source.reserve(selected.size());
  const auto cls = static_cast<std::uint16_t>(std::max(0, instance.class_id));
  const double tan_tilt = std::tan(p.max_tilt_deg * M_PI / 180.0);
  for (auto s : selected) {
    const std::size_t i = s;
    const bool filled = c.state[i] == kFixed && c.z[i] != c.raw[i];
    bool grazing = false;
    if (p.max_tilt_deg < 90 && c.dist[i] <= p.band_px * kChamferUnit &&
        (c.state[i] == kGood || c.state[i] == kFixed)) {
      const int x = static_cast<int>(s % static_cast<std::uint32_t>(c.w));
      const int y = static_cast<int>(s / static_cast<std::uint32_t>(c.w));
      const auto fit = fit_surface(c, x, y, p.support_radius, p.min_support, false, [&](std::size_t j) {
        return c.state[j] == kGood || c.state[j] == kFixed;
      });
      // Surface tilt against the viewing direction: metric slope = (dz/dpx) * f / z.
      const double gu = fit.dzdu * frame.intrinsics.fx / c.z[i], gv = fit.dzdv * frame.intrinsics.fy / c.z[i];
      grazing = fit.z > 0 && std::sqrt(gu * gu + gv * gv) > tan_tilt &&
                fit.rms > p.grazing_rms_factor * p.noise_coeff * fit.z * fit.z;
    }
    const bool edge_drop = c.dist[i] <= p.drop_within_px * kChamferUnit ||
                           (filled && c.dist[i] <= p.drop_filled_within_px * kChamferUnit);
    if (c.state[i] != kGood && c.state[i] != kFixed) {
      if (low.empty() || !low[i]) ++res.unresolved;
      continue;
    }
    if (edge_drop || grazing) {
      ++res.edge_dropped;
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
    if (c.state[i] == kFixed && c.z[i] != c.raw[i])
      src = c.raw[i] > 0 ? DepthSource::Repaired : DepthSource::Recovered;
    res.recovered += src == DepthSource::Recovered;
    res.repaired += src == DepthSource::Repaired;
    res.points.push_back(op);
    res.source.push_back(src);
  }
}

}  // namespace objrecon
