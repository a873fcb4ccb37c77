// TsdfVolume::absorb (model merging, fuser.cpp), kept apart from the integration code.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "objrecon/fusion/tsdf_volume.hpp"

namespace objrecon::fusion {

std::size_t TsdfVolume::absorb(const TsdfVolume& other) {
  const SdfGrid& o = other.grid_;
  if (o.size() == 0) return 0;
  const double vs = params_.voxel_size;
  if (std::abs(o.voxel_size - vs) > 1e-12) throw std::invalid_argument("TsdfVolume::absorb: voxel sizes differ");
  ensure_contains(o.origin, o.center(o.nx - 1, o.ny - 1, o.nz - 1));
  Eigen::Vector3i off;
  for (int a = 0; a < 3; ++a) off[a] = static_cast<int>(std::lround((o.origin[a] - grid_.origin[a]) / vs));
  const float wmax = params_.max_weight;
  std::size_t updated = 0;
  for (int k = 0; k < o.nz; ++k)
    for (int j = 0; j < o.ny; ++j)
      for (int i = 0; i < o.nx; ++i) {
        const std::size_t s = o.index(i, j, k);
        const float wo = o.weight[s];
        if (!(wo > 0)) continue;
        const std::size_t d = grid_.index(i + off.x(), j + off.y(), k + off.z());
        float& w = grid_.weight[d];
        grid_.sdf[d] = (grid_.sdf[d] * w + o.sdf[s] * wo) / (w + wo);
        Eigen::Vector3f& ca = color_avg_[d];
        ca = (ca * w + other.color_avg_[s] * wo) / (w + wo);
        grid_.color[d] = Rgb8{static_cast<std::uint8_t>(std::clamp(std::lround(ca.x()), 0L, 255L)),
                              static_cast<std::uint8_t>(std::clamp(std::lround(ca.y()), 0L, 255L)),
                              static_cast<std::uint8_t>(std::clamp(std::lround(ca.z()), 0L, 255L))};
        w = std::min(w + wo, wmax);
        ++updated;
      }
  integrations_ += other.integrations_;
  return updated;
}

}  // namespace objrecon::fusion
