// FusionRun::carry_masks: the masks of a frame that `--segment-every N` does not segment.
#include <algorithm>

#include "objrecon/fusion/model_projection.hpp"
#include "objrecon/pipeline/fusion_run.hpp"

namespace objrecon::pipeline {
namespace {

/// The object models of the fuser, as project_models takes them.
std::vector<fusion::ProjectableModel> models_of(const fusion::Fuser& fuser) {
  std::vector<fusion::ProjectableModel> out;
  for (const auto& o : fuser.objects()) out.push_back({o.id, o.class_id, o.class_name, &o.volume.grid(), o.T_world_obj});
  return out;
}

/// Non-zero pixels grown by r pixels (square), so that an object moved a little in the image
/// since the pose it was projected at stays covered.
LabelImage dilate(const LabelImage& in, int r) {
  LabelImage rows(in.width, in.height, 0), out(in.width, in.height, 0);
  for (int v = 0; v < in.height; ++v) {
    int last = -1000000;
    for (int u = 0; u < in.width; ++u) {
      if (in.at(u, v)) last = u;
      if (u - last <= r) rows.at(u, v) = 1;
    }
    last = 1000000;
    for (int u = in.width - 1; u >= 0; --u) {
      if (in.at(u, v)) last = u;
      if (last - u <= r) rows.at(u, v) = 1;
    }
  }
  for (int u = 0; u < in.width; ++u) {
    int last = -1000000;
    for (int v = 0; v < in.height; ++v) {
      if (rows.at(u, v)) last = v;
      if (v - last <= r) out.at(u, v) = 1;
    }
    last = 1000000;
    for (int v = in.height - 1; v >= 0; --v) {
      if (rows.at(u, v)) last = v;
      if (last - v <= r) out.at(u, v) = 1;
    }
  }
  return out;
}

}  // namespace

bool FusionRun::carry_masks(const Frame& frame, std::vector<Instance>& instances) {
  const fusion::Fuser& f = fuser_;
  if (f.objects().empty() || f.trajectory().empty()) return false;
  const int W = frame.depth.width, H = frame.depth.height;
  const auto models = models_of(f);
  fusion::ProjectionParams pp;  // every fused voxel counts: a model may be one view old
  std::optional<Eigen::Isometry3d> pose = known_pose(frame);
  if (!pose) {
    fusion::FrameFusion ff;
    if (f.params().track_static_only) {
      // The objects where they were at the previous pose, grown by 12 px, stay out of ICP.
      const LabelImage exclude =
          dilate(fusion::project_models(models, frame.intrinsics, W, H, f.trajectory().back(), nullptr, pp).owner, 12);
      pose = fuser_.track_camera(frame, &exclude, ff);
    } else {
      pose = fuser_.track_camera(frame, nullptr, ff);
    }
  }
  const fusion::ProjectedMasks pm = fusion::project_models(models, frame.intrinsics, W, H, *pose, &frame.depth, pp);
  instances.clear();
  for (const auto& pi : pm.instances) {
    Instance in;
    in.mask = pi.mask;
    in.class_id = pi.class_id;
    in.class_name = pi.class_name;
    in.score = 1.0f;
    in.box = pi.box;
    instances.push_back(std::move(in));
  }
  carried_pose_ = std::make_pair(frame.index, *pose);
  return true;
}

}  // namespace objrecon::pipeline
