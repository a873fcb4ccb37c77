// TsdfVolume::absorb (model merging, fuser.cpp), kept apart from the integration code. Works
// on the sparse cubes: each cube observed in the other volume is added to the same cube here.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "objrecon/fusion/tsdf_volume.hpp"

namespace objrecon::fusion {

std::size_t TsdfVolume::absorb(const TsdfVolume& other) {
  if (other.block_coord_.empty()) return 0;
  if (std::abs(other.params_.voxel_size - params_.voxel_size) > 1e-12)
    throw std::invalid_argument("TsdfVolume::absorb: voxel sizes differ");
  const Eigen::Vector3i s_lo = integrations_ ? seen_lo_.cwiseMin(other.seen_lo_) : other.seen_lo_;
  const Eigen::Vector3i s_hi = integrations_ ? seen_hi_.cwiseMax(other.seen_hi_) : other.seen_hi_;
  if (((s_hi - s_lo).cast<double>() * params_.voxel_size).maxCoeff() > params_.max_extent)
    throw std::invalid_argument("TsdfVolume: object larger than max_extent (" + std::to_string(params_.max_extent) + " m)");
  seen_lo_ = s_lo;
  seen_hi_ = s_hi;
  Eigen::Vector3i lo = other.block_coord_[0], hi = lo;
  for (const auto& c : other.block_coord_) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  ensure_index(lo, hi);
  const float wmax = params_.max_weight;
  std::size_t updated = 0;
  for (std::size_t b = 0; b < other.block_coord_.size(); ++b) {
    const std::size_t so = b * kCubeVoxels;
    const std::int32_t id = block_at(other.block_coord_[b]);
    mark_dirty(id);
    const std::size_t d0 = static_cast<std::size_t>(id) * kCubeVoxels;
    for (std::size_t v = 0; v < kCubeVoxels; ++v) {
      const float wo = other.weight_[so + v];
      if (!(wo > 0)) continue;
      const std::size_t d = d0 + v;
      float& w = weight_[d];
      sdf_[d] = (sdf_[d] * w + other.sdf_[so + v] * wo) / (w + wo);
      color_avg_[d] = (color_avg_[d] * w + other.color_avg_[so + v] * wo) / (w + wo);
      w = std::min(w + wo, wmax);
      ++updated;
    }
  }
  integrations_ += other.integrations_;
  return updated;
}

}  // namespace objrecon::fusion
