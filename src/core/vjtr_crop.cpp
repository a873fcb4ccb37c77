#include "vjtr_crop.hpp"

namespace objrecon::detail {
namespace {

/// Chamfer distance inside the crop. Pixels outside the image count as object (the image
/// border is no depth edge); pixels outside the box but inside the image count as background.
void chamfer(Crop& c, int img_w, int img_h) {
  const int W = c.w + 2, H = c.h + 2;
  std::vector<int>& d = c.work;  // every element is set in the first pass
  d.assign(static_cast<std::size_t>(W) * H, 0);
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

}  // namespace

/// The crop covers the mask's box plus a one-pixel margin (inside the image), so that every
/// mask pixel's 8 neighbours lie in it.
Crop make_crop(const Frame& f, const Instance& inst, const BBox& b, const VjtrParams& p) {
  Crop c;
  make_crop(f, inst, b, p, c);
  return c;
}

void make_crop(const Frame& f, const Instance& inst, const BBox& b, const VjtrParams& p, Crop& c) {
  c.u0 = std::max(0, b.u0 - 1);
  c.v0 = std::max(0, b.v0 - 1);
  c.w = std::min(f.depth.width, b.u1 + 1) - c.u0;
  c.h = std::min(f.depth.height, b.v1 + 1) - c.v0;
  const std::size_t n = static_cast<std::size_t>(c.w) * c.h;
  c.state.assign(n, kOutside);
  c.raw.assign(n, 0.0f);
  for (int y = 0; y < c.h; ++y) {
    for (int x = 0; x < c.w; ++x) {
      const int u = c.u0 + x, v = c.v0 + y;
      if (!inst.mask.at(u, v)) continue;
      float z = f.depth.at(u, v);
      if (!(std::isfinite(z) && z >= p.min_depth_m && z <= p.max_depth_m)) z = 0.0f;
      c.state[c.at(x, y)] = kUnknown;
      c.raw[c.at(x, y)] = z;
    }
  }
  c.z = c.raw;
  chamfer(c, f.depth.width, f.depth.height);
}

}  // namespace objrecon::detail
