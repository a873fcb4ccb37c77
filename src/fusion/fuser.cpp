#include "objrecon/fusion/fuser.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace objrecon::fusion {
namespace {

std::uint64_t cell_key(const Eigen::Vector3f& p, double spacing) {
  auto c = [&](float x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / spacing)) + (1 << 20)) & 0x1FFFFF; };
  return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
}

}  // namespace

void FusionParams::validate() const {
  tsdf.validate();
  mesh.validate();
  icp.validate();
  association.validate();
  if (!(sample_spacing > 0)) throw std::invalid_argument("FusionParams: sample_spacing must be > 0");
  if (!(keyframe_min_fraction >= 0 && keyframe_min_fraction <= 1))
    throw std::invalid_argument("FusionParams: keyframe_min_fraction must be in [0, 1]");
  if (!(min_weight > 0)) throw std::invalid_argument("FusionParams: min_weight must be > 0");
}

Fuser::Fuser(const FusionParams& params) : params_(params) { params_.validate(); }

Eigen::Isometry3d Fuser::track(const Frame& frame, const FrameReconstruction& rec, FrameFusion& out) {
  const LabelImage* exclude =
      params_.track_static_only && rec.instances.same_size(frame.depth) ? &rec.instances : nullptr;
  std::vector<VertexMap>& pyr = cur_pyramid_;  // reused: the keyframe's buffers swap in and out
  make_pyramid(frame.depth, frame.intrinsics, exclude, params_.icp, pyr);
  if (trajectory_.empty()) {
    std::swap(key_pyramid_, pyr);
    T_world_key_ = Eigen::Isometry3d::Identity();
    return Eigen::Isometry3d::Identity();
  }
  const Eigen::Isometry3d prev = trajectory_.back();
  const IcpResult r = align(key_pyramid_, pyr, T_world_key_.inverse() * prev, params_.icp);
  Eigen::Isometry3d T = prev;
  if (r.ok) {
    T = T_world_key_ * r.T_ref_cur;
    out.icp_rmse = r.rmse;
  } else {
    out.tracked = false;
  }
  if (!r.ok || r.valid_fraction < params_.keyframe_min_fraction) {
    std::swap(key_pyramid_, pyr);
    T_world_key_ = T;
  }
  return T;
}

FrameFusion Fuser::process(const Frame& frame, const FrameReconstruction& rec,
                           const std::optional<Eigen::Isometry3d>& T_world_cam) {
  FrameFusion out;
  out.T_world_cam = T_world_cam ? *T_world_cam : track(frame, rec, out);
  trajectory_.push_back(out.T_world_cam);
  out.object_ids.assign(rec.objects.size(), 0);
  if (!rec.instances.same_size(frame.depth)) return out;

  std::vector<InstanceSummary> inst;
  std::vector<std::size_t> which;  // rec.objects index of each summary
  for (std::size_t i = 0; i < rec.objects.size(); ++i) {
    const ObjectReconstruction& o = rec.objects[i];
    if (o.points.size() < params_.min_points) continue;
    InstanceSummary s;
    s.class_id = o.class_id;
    s.label = o.id;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : o.points) c += p.p.cast<double>();
    s.centroid = out.T_world_cam * (c / static_cast<double>(o.points.size()));
    inst.push_back(s);
    which.push_back(i);
  }
  for (std::uint16_t l : rec.instances.data)
    for (auto& s : inst)
      if (s.label == l && l != 0) ++s.pixels;
  std::vector<ModelSummary> models;
  models.reserve(objects_.size());
  for (const auto& m : objects_) models.push_back({m.class_id, m.centroid, &m.samples});
  const std::vector<int> match = associate(models, inst, rec.instances, frame.depth, frame.intrinsics, out.T_world_cam,
                                           params_.association);
  for (std::size_t s = 0; s < inst.size(); ++s) {
    const ObjectReconstruction& o = rec.objects[which[s]];
    if (match[s] < 0) {
      FusedObject obj{static_cast<int>(objects_.size()) + 1, o.class_id, o.class_name, frame.index, frame.index, 0,
                      TsdfVolume(params_.tsdf), {}, {}, Eigen::Vector3d::Zero()};
      objects_.push_back(std::move(obj));
    }
    FusedObject& obj = match[s] < 0 ? objects_.back() : objects_[static_cast<std::size_t>(match[s])];
    if (obj.class_id == 0 && o.class_id != 0) {
      obj.class_id = o.class_id;
      obj.class_name = o.class_name;
    }
    obj.volume.integrate(o.points, frame.intrinsics, out.T_world_cam);
    obj.last_frame = frame.index;
    ++obj.frames_seen;
    for (const auto& p : o.points) {
      const Eigen::Vector3f w = (out.T_world_cam * p.p.cast<double>()).cast<float>();
      if (obj.sample_cells.emplace(cell_key(w, params_.sample_spacing), obj.samples.size()).second) obj.samples.push_back(w);
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : obj.samples) c += p.cast<double>();
    obj.centroid = c / static_cast<double>(obj.samples.size());
    out.object_ids[which[s]] = obj.id;
  }
  return out;
}

std::vector<FusedPoint> Fuser::points(std::size_t i) const {
  return objects_.at(i).volume.extract_points(params_.min_weight);
}

SurfaceMesh Fuser::mesh(std::size_t i) const {
  MeshParams mp = params_.mesh;
  mp.min_weight = std::max(mp.min_weight, params_.min_weight);
  return extract_mesh(objects_.at(i).volume.grid(), mp);
}

}  // namespace objrecon::fusion
