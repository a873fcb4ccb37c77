// Model merging of the Fuser: one object that the segmenter split into two models (the pieces
// of a split object, or a new ID after a missed association) becomes one model again.
#include <algorithm>
#include <cmath>
#include <set>

#include "objrecon/fusion/fuser.hpp"

namespace objrecon::fusion {
namespace {

/// Share of `small`'s samples (at pose T_world_small) within r of a sample of `big`.
double sample_overlap(const FusedObject& small, const FusedObject& big, double r, double spacing) {
  if (small.samples.empty()) return 0;
  const Eigen::Isometry3d T = big.T_world_obj.inverse() * small.T_world_obj;
  const int reach = static_cast<int>(std::ceil(r / spacing));
  std::size_t near = 0;
  for (const auto& s : small.samples) {
    const Eigen::Vector3f q = (T * s.cast<double>()).cast<float>();
    bool found = false;
    for (int dz = -reach; dz <= reach && !found; ++dz)
      for (int dy = -reach; dy <= reach && !found; ++dy)
        for (int dx = -reach; dx <= reach && !found; ++dx) {
          const Eigen::Vector3f c = q + static_cast<float>(spacing) * Eigen::Vector3i(dx, dy, dz).cast<float>();
          const auto it = big.sample_cells.find(detail::cell_key(c, spacing));
          found = it != big.sample_cells.end() && (big.samples[it->second] - q).norm() <= r;
        }
    near += found;
  }
  return static_cast<double>(near) / static_cast<double>(small.samples.size());
}

}  // namespace

void Fuser::note_evidence(const Association& as, const std::vector<std::size_t>& target) {
  std::set<std::size_t> seen(target.begin(), target.end());
  for (auto a = seen.begin(); a != seen.end(); ++a)
    for (auto b = std::next(a); b != seen.end(); ++b) {
      const int x = objects_[*a].id, y = objects_[*b].id;
      ++evidence_[{std::min(x, y), std::max(x, y)}].apart;
    }
  std::set<std::pair<int, int>> once;
  for (const auto& [m1, m2] : as.shared) {
    const int x = objects_[static_cast<std::size_t>(m1)].id, y = objects_[static_cast<std::size_t>(m2)].id;
    if (once.insert({std::min(x, y), std::max(x, y)}).second) ++evidence_[{std::min(x, y), std::max(x, y)}].together;
  }
}

void Fuser::merge_models(std::size_t frame, FrameFusion& out) {
  for (bool again = true; again;) {
    again = false;
    for (std::size_t i = 0; i < objects_.size() && !again; ++i)
      for (std::size_t j = i + 1; j < objects_.size() && !again; ++j) {
        FusedObject& A = objects_[i];  // the older (lower id)
        FusedObject& B = objects_[j];
        if (A.class_id != 0 && B.class_id != 0 && A.class_id != B.class_id) continue;
        const auto ev = evidence_.find({std::min(A.id, B.id), std::max(A.id, B.id)});
        const PairEvidence e = ev == evidence_.end() ? PairEvidence{} : ev->second;
        if (e.apart > 0 && e.together <= e.apart) continue;
        // Volumes fuse voxel to voxel: only models in the same frame (both static, or together).
        const Eigen::Isometry3d R = A.T_world_obj.inverse() * B.T_world_obj;
        if (R.translation().norm() > 1e-6 || Eigen::AngleAxisd(R.linear()).angle() > 1e-6) continue;
        const bool b_small = B.samples.size() <= A.samples.size();
        const double ov = sample_overlap(b_small ? B : A, b_small ? A : B, params_.merge_radius, params_.sample_spacing);
        if (ov < params_.merge_min_overlap) continue;
        // Merge B into A.
        A.volume.absorb(B.volume);
        for (const auto& s : B.samples)
          if (A.sample_cells.emplace(detail::cell_key(s, params_.sample_spacing), A.samples.size()).second) A.samples.push_back(s);
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (const auto& p : A.samples) c += p.cast<double>();
        A.centroid = c / static_cast<double>(A.samples.size());
        std::vector<ObjectPoseAt> poses = A.poses;
        for (const auto& p : B.poses)
          if (std::none_of(A.poses.begin(), A.poses.end(), [&](const ObjectPoseAt& q) { return q.frame == p.frame; }))
            poses.push_back(p);
        std::sort(poses.begin(), poses.end(), [](const ObjectPoseAt& a, const ObjectPoseAt& b) { return a.frame < b.frame; });
        A.poses = std::move(poses);
        A.frames_seen = A.poses.size();
        A.first_frame = std::min(A.first_frame, B.first_frame);
        A.last_frame = std::max(A.last_frame, B.last_frame);
        if (A.class_id == 0 && B.class_id != 0) {
          A.class_id = B.class_id;
          A.class_name = B.class_name;
        }
        A.moving = A.moving || B.moving;
        A.merged.insert(A.merged.end(), B.merged.begin(), B.merged.end());
        A.merged.emplace_back(B.id, frame);
        out.merges.emplace_back(B.id, A.id);
        for (int& id : out.object_ids)
          if (id == B.id) id = A.id;
        for (auto it = evidence_.begin(); it != evidence_.end();)
          it = it->first.first == B.id || it->first.second == B.id ? evidence_.erase(it) : std::next(it);
        objects_.erase(objects_.begin() + static_cast<std::ptrdiff_t>(j));
        again = true;
      }
  }
}

}  // namespace objrecon::fusion
