#include "objrecon/fusion/fuser.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace objrecon::fusion {

std::uint64_t detail::cell_key(const Eigen::Vector3f& p, double spacing) {
  auto c = [&](float x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / spacing)) + (1 << 20)) & 0x1FFFFF; };
  return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
}

void FusionParams::validate() const {
  tsdf.validate();
  mesh.validate();
  icp.validate();
  association.validate();
  if (!(sample_spacing > 0)) throw std::invalid_argument("FusionParams: sample_spacing must be > 0");
  if (!(keyframe_min_fraction >= 0 && keyframe_min_fraction <= 1))
    throw std::invalid_argument("FusionParams: keyframe_min_fraction must be in [0, 1]");
  if (!(min_weight > 0)) throw std::invalid_argument("FusionParams: min_weight must be > 0");
  motion.validate();
  if (!(merge_min_overlap > 0 && merge_min_overlap <= 1)) throw std::invalid_argument("FusionParams: merge_min_overlap must be in (0, 1]");
  if (!(merge_radius > 0)) throw std::invalid_argument("FusionParams: merge_radius must be > 0");
}

Fuser::Fuser(const FusionParams& params) : params_(params) { params_.validate(); }

Eigen::Isometry3d Fuser::track(const Frame& frame, const FrameReconstruction& rec, FrameFusion& out) {
  const LabelImage* exclude =
      params_.track_static_only && rec.instances.same_size(frame.depth) ? &rec.instances : nullptr;
  return track_camera(frame, exclude, out);
}

Eigen::Isometry3d Fuser::track_camera(const Frame& frame, const LabelImage* exclude, FrameFusion& out) {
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
  for (const auto& m : objects_) models.push_back({m.class_id, m.world_centroid(), &m.samples, m.T_world_obj});
  const Association as = associate_instances(models, inst, rec.instances, frame.depth, frame.intrinsics,
                                             out.T_world_cam, params_.association);
  // Every instance's object (new ones appended); the pieces of a split object share one.
  std::vector<std::size_t> target(inst.size());
  const std::size_t existing = objects_.size();
  for (std::size_t s = 0; s < inst.size(); ++s) {
    if (as.match[s] >= 0) {
      target[s] = static_cast<std::size_t>(as.match[s]);
      continue;
    }
    const ObjectReconstruction& o = rec.objects[which[s]];
    FusedObject obj;
    obj.id = next_id_++;
    obj.class_id = o.class_id;
    obj.class_name = o.class_name;
    obj.first_frame = obj.last_frame = frame.index;
    obj.volume = TsdfVolume(params_.tsdf);
    target[s] = objects_.size();
    objects_.push_back(std::move(obj));
  }
  // Each object's kept points of this frame (the pieces of a split object joined).
  std::vector<std::vector<std::size_t>> mine(objects_.size());
  for (std::size_t s = 0; s < inst.size(); ++s) mine[target[s]].push_back(s);
  std::vector<std::vector<ObjectPoint>> joined(objects_.size());
  std::vector<const std::vector<ObjectPoint>*> pts_of(objects_.size(), nullptr);
  for (std::size_t t = 0; t < objects_.size(); ++t) {
    if (mine[t].empty()) continue;
    pts_of[t] = &rec.objects[which[mine[t][0]]].points;
    if (mine[t].size() == 1) continue;
    for (std::size_t s : mine[t]) joined[t].insert(joined[t].end(), rec.objects[which[s]].points.begin(), rec.objects[which[s]].points.end());
    pts_of[t] = &joined[t];
  }
  std::vector<bool> hold(objects_.size(), false);
  if (params_.track_objects) track_objects(pts_of, existing, out.T_world_cam, T_world_cam.has_value(), hold);
  for (std::size_t t = 0; t < objects_.size(); ++t) {
    if (mine[t].empty()) continue;
    const std::vector<ObjectPoint>* pts = pts_of[t];
    FusedObject& obj = objects_[t];
    for (std::size_t s : mine[t]) {
      const ObjectReconstruction& o = rec.objects[which[s]];
      if (obj.class_id == 0 && o.class_id != 0) {
        obj.class_id = o.class_id;
        obj.class_name = o.class_name;
      }
      out.object_ids[which[s]] = obj.id;
    }
    obj.last_frame = frame.index;
    ++obj.frames_seen;
    if (hold[t]) continue;  // its pose is in doubt (moving?): not fused this frame
    const Eigen::Isometry3d T_obj_cam = obj.T_world_obj.inverse() * out.T_world_cam;
    obj.volume.integrate(*pts, frame.intrinsics, T_obj_cam);
    obj.poses.push_back({frame.index, obj.T_world_obj});
    for (const auto& p : *pts) {
      const Eigen::Vector3f w = (T_obj_cam * p.p.cast<double>()).cast<float>();
      if (obj.sample_cells.emplace(detail::cell_key(w, params_.sample_spacing), obj.samples.size()).second) obj.samples.push_back(w);
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : obj.samples) c += p.cast<double>();
    obj.centroid = c / static_cast<double>(obj.samples.size());
  }
  if (params_.merge_models) {
    note_evidence(as, target);
    merge_models(frame.index, out);
  }
  return out;
}

void Fuser::track_objects(const std::vector<const std::vector<ObjectPoint>*>& pts, std::size_t existing,
                          const Eigen::Isometry3d& T_world_cam, bool camera_known, std::vector<bool>& hold) {
  hold.assign(objects_.size(), false);
  // 1. Each seen object's pose from its points, predicted by constant velocity once moving.
  std::vector<std::optional<Eigen::Isometry3d>> est(existing);
  std::vector<ObjectMotionResult> fit(existing);
  for (std::size_t t = 0; t < existing; ++t) {
    if (!pts[t]) continue;
    FusedObject& obj = objects_[t];
    Eigen::Isometry3d pred = obj.T_world_obj;
    const std::size_t n = obj.poses.size();
    if (obj.moving && n >= 2) pred = obj.poses[n - 1].T_world_obj * obj.poses[n - 2].T_world_obj.inverse() * obj.T_world_obj;
    // Not confirmed yet: on from the last unconfirmed pose, at its speed since the previous one.
    if (!obj.moving && obj.moving_votes > 0)
      pred = obj.T_candidate * obj.T_candidate_prev.inverse() * obj.T_candidate;
    const ObjectMotionResult r = align_to_model(*pts[t], obj.volume.grid(), params_.tsdf.truncation, obj.samples,
                                                pred.inverse() * T_world_cam, 1e-3f, params_.motion);
    if (r.ok) est[t] = T_world_cam * r.T_obj_cam.inverse();
    fit[t] = r;
  }
  // World motion of an object against its current pose, and whether two motions agree (as
  // seen at both objects' centroids, within the moving thresholds).
  auto motion = [&](std::size_t t) { return Eigen::Isometry3d(*est[t] * objects_[t].T_world_obj.inverse()); };
  auto agree = [&](std::size_t a, std::size_t b) {
    const Eigen::Isometry3d Da = motion(a), Db = motion(b);
    for (std::size_t t : {a, b}) {
      const Eigen::Vector3d c = objects_[t].world_centroid();
      if ((Da * c - Db * c).norm() > params_.motion.moving_translation) return false;
    }
    return Eigen::AngleAxisd(Da.linear().transpose() * Db.linear()).angle() * 180 / M_PI <= params_.motion.moving_rotation_deg;
  };
  // 2. The background's apparent motion: when most static objects (at least two) agree on one
  // motion, that is the camera's error, and an object moves only against it.
  std::vector<std::size_t> still;
  for (std::size_t t = 0; t < existing; ++t)
    if (est[t] && !objects_[t].moving) still.push_back(t);
  Eigen::Isometry3d C_inv = Eigen::Isometry3d::Identity();
  std::size_t best = 0, best_n = 0;
  for (std::size_t a : still) {
    std::size_t n = 0;
    for (std::size_t b : still) n += agree(a, b);
    if (n > best_n) best = a, best_n = n;
  }
  const bool consensus = best_n >= 2 && 2 * best_n > still.size();
  if (consensus) C_inv = motion(best).inverse();
  // 3. An object whose pose left its current one by more than the thresholds is moving.
  for (std::size_t t = 0; t < existing; ++t) {
    if (!est[t]) continue;
    FusedObject& obj = objects_[t];
    if (!obj.moving) {
      // With a tracked camera only the other objects tell its error from a motion.
      if (!camera_known && !consensus) {
        obj.moving_votes = 0;
        continue;
      }
      const Eigen::Isometry3d D = C_inv * motion(t);
      const double shift = (D * obj.world_centroid() - obj.world_centroid()).norm();
      const double turn = Eigen::AngleAxisd(D.linear()).angle() * 180 / M_PI;
      bool off = shift > params_.motion.moving_translation || turn > params_.motion.moving_rotation_deg;
      if (off) {  // does the model still explain the points where it stood (moved with the background)?
        const Eigen::Isometry3d T_static = C_inv.inverse() * obj.T_world_obj;
        const ObjectMotionResult s = evaluate_pose(*pts[t], obj.volume.grid(), params_.tsdf.truncation,
                                                   T_static.inverse() * T_world_cam, 1e-3f, params_.motion);
        off = !(s.ok && s.inlier_fraction >= 0.8 * fit[t].inlier_fraction &&
                s.rmse <= fit[t].rmse + params_.motion.static_fit_margin);
      }
      if (!off) {
        obj.moving_votes = 0;
        continue;
      }
      obj.T_candidate_prev = obj.moving_votes > 0 ? obj.T_candidate : obj.T_world_obj;
      obj.T_candidate = *est[t];
      // Moving once it was off in moving_frames frames in a row; until then it is not fused.
      if (++obj.moving_votes < params_.motion.moving_frames) {
        hold[t] = true;
        continue;
      }
      obj.moving = true;
    }
    obj.T_world_obj = *est[t];
  }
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
