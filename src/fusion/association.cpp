#include "objrecon/fusion/association.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "objrecon/core/camera.hpp"

namespace objrecon::fusion {

void AssociationParams::validate() const {
  auto bad = [](const char* m) { throw std::invalid_argument(std::string("AssociationParams: ") + m); };
  if (!(min_overlap > 0 && min_overlap <= 1)) bad("min_overlap must be in (0, 1]");
  if (!(max_centroid_distance > 0)) bad("max_centroid_distance must be > 0");
  if (!(centroid_only_distance >= 0)) bad("centroid_only_distance must be >= 0");
  if (splat_radius_px < 0) bad("splat_radius_px must be >= 0");
  if (!(occlusion_tolerance > 0)) bad("occlusion_tolerance must be > 0");
  if (!(piece_min_cover > 0 && piece_min_cover <= 1)) bad("piece_min_cover must be in (0, 1]");
}

std::vector<int> associate(const std::vector<ModelSummary>& models, const std::vector<InstanceSummary>& instances,
                           const LabelImage& image, const DepthImage& depth, const Intrinsics& K,
                           const Eigen::Isometry3d& T_world_cam, const AssociationParams& params) {
  return associate_instances(models, instances, image, depth, K, T_world_cam, params).match;
}

Association associate_instances(const std::vector<ModelSummary>& models, const std::vector<InstanceSummary>& instances,
                                const LabelImage& image, const DepthImage& depth, const Intrinsics& K,
                                const Eigen::Isometry3d& T_world_cam, const AssociationParams& params) {
  params.validate();
  if (!image.same_size(depth)) throw std::invalid_argument("associate: instance image and depth differ in size");
  Association out;
  out.match.assign(instances.size(), -1);
  out.piece.assign(instances.size(), false);
  std::vector<int>& match = out.match;
  if (models.empty() || instances.empty()) return out;
  // Per instance: (cover of its mask, model) of the admissible models, and the models it overlaps.
  std::vector<std::pair<double, int>> best_cover(instances.size(), {0.0, -1});
  std::vector<std::vector<int>> overlapping(instances.size());
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  std::vector<std::size_t> slot(65536, instances.size());  // label -> instance index
  for (std::size_t i = 0; i < instances.size(); ++i) slot[instances[i].label] = i;
  // (score, model, instance) of every admissible pair.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  Image<std::uint8_t> marked(image.width, image.height, 0);
  std::vector<std::size_t> touched;
  for (std::size_t m = 0; m < models.size(); ++m) {
    const ModelSummary& M = models[m];
    // Splat the visible samples; count marked pixels and their overlap with each instance.
    std::vector<std::size_t> hits(instances.size(), 0);
    std::size_t area = 0;
    touched.clear();
    if (M.samples) {
      const int r = params.splat_radius_px;
      const Eigen::Isometry3d T_cam_model = T_cam_world * M.T_world_model;
      for (const auto& s : *M.samples) {
        const Eigen::Vector3d pc = T_cam_model * s.cast<double>();
        if (pc.z() <= 1e-3) continue;
        const Eigen::Vector2d uv = project(K, pc);
        const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
        if (!image.inside(u, v)) continue;
        const float z = depth.at(u, v);
        if (z > 0 && pc.z() > z + params.occlusion_tolerance) continue;  // hidden behind something
        for (int dv = -r; dv <= r; ++dv)
          for (int du = -r; du <= r; ++du) {
            if (!image.inside(u + du, v + dv)) continue;
            const std::size_t idx = image.index(u + du, v + dv);
            if (marked.data[idx]) continue;
            marked.data[idx] = 1;
            touched.push_back(idx);
            ++area;
            const std::size_t inst = slot[image.data[idx]];
            if (image.data[idx] != 0 && inst < instances.size()) ++hits[inst];
          }
      }
      for (std::size_t idx : touched) marked.data[idx] = 0;
    }
    for (std::size_t i = 0; i < instances.size(); ++i) {
      const InstanceSummary& I = instances[i];
      if (M.class_id != 0 && I.class_id != 0 && M.class_id != I.class_id) continue;
      const double dist = (M.centroid - I.centroid).norm();
      if (dist > params.max_centroid_distance) continue;
      const double denom = static_cast<double>(std::max<std::size_t>(1, std::min(area, I.pixels)));
      const double overlap = static_cast<double>(hits[i]) / denom;
      const double cover = static_cast<double>(hits[i]) / static_cast<double>(std::max<std::size_t>(1, I.pixels));
      if (cover > best_cover[i].first) best_cover[i] = {cover, static_cast<int>(m)};
      if (overlap >= params.min_overlap) overlapping[i].push_back(static_cast<int>(m));
      if (overlap >= params.min_overlap) pairs.emplace_back(1.0 + overlap, m, i);
      else if (dist <= params.centroid_only_distance) pairs.emplace_back(1.0 - dist / params.max_centroid_distance, m, i);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::vector<bool> model_used(models.size(), false);
  for (const auto& [score, m, i] : pairs) {
    (void)score;
    if (model_used[m] || match[i] >= 0) continue;
    model_used[m] = true;
    match[i] = static_cast<int>(m);
  }
  for (std::size_t i = 0; i < instances.size(); ++i) {
    if (params.join_pieces && match[i] < 0 && best_cover[i].second >= 0 && best_cover[i].first >= params.piece_min_cover) {
      match[i] = best_cover[i].second;
      out.piece[i] = true;
    }
    const auto& ov = overlapping[i];
    for (std::size_t a = 0; a < ov.size(); ++a)
      for (std::size_t b = a + 1; b < ov.size(); ++b) out.shared.emplace_back(std::min(ov[a], ov[b]), std::max(ov[a], ov[b]));
  }
  return out;
}

}  // namespace objrecon::fusion
