#include "objrecon/core/types.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace objrecon {

void Intrinsics::validate() const {
  const double vals[] = {fx, fy, cx, cy, skew};
  for (double x : vals) {
    if (!std::isfinite(x)) throw std::invalid_argument("intrinsics contain a non-finite value");
  }
  if (fx <= 0 || fy <= 0) {
    std::ostringstream os;
    os << "intrinsics have a non-positive focal length (fx=" << fx << ", fy=" << fy << ")";
    throw std::invalid_argument(os.str());
  }
}

Eigen::Matrix3d Intrinsics::matrix() const {
  Eigen::Matrix3d K;
  K << fx, skew, cx, 0, fy, cy, 0, 0, 1;  // Eq. (1)
  return K;
}

BBox mask_bbox(const MaskImage& mask) { return mask_bbox(mask, BBox{0, 0, mask.width, mask.height}); }

BBox mask_bbox(const MaskImage& mask, const BBox& within) {
  BBox b{mask.width, mask.height, 0, 0};
  bool any = false;
  for (int v = std::max(0, within.v0); v < std::min(mask.height, within.v1); ++v) {
    for (int u = std::max(0, within.u0); u < std::min(mask.width, within.u1); ++u) {
      if (!mask.at(u, v)) continue;
      any = true;
      b.u0 = std::min(b.u0, u);
      b.v0 = std::min(b.v0, v);
      b.u1 = std::max(b.u1, u + 1);
      b.v1 = std::max(b.v1, v + 1);
    }
  }
  return any ? b : BBox{};
}

std::size_t mask_area(const MaskImage& mask) {
  std::size_t n = 0;
  for (auto x : mask.data) n += x != 0;
  return n;
}

}  // namespace objrecon
