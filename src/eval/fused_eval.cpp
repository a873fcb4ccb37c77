#include "objrecon/eval/fused_eval.hpp"
#include "objrecon/eval/recon_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <unordered_map>

#include <Eigen/Geometry>

#include "objrecon/core/camera.hpp"
#include "objrecon/core/mesh_distance.hpp"
#include "objrecon/core/rasterizer.hpp"
#include "objrecon/eval/fused_segments.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/mesh_io.hpp"

namespace objrecon::eval {
namespace {

using nlohmann::json;

/// objects/<id>.ply as written by run --fuse: positions only.
std::vector<Eigen::Vector3d> read_fused_points(const std::filesystem::path& path,
                                               std::vector<OrientedPoint>* oriented = nullptr) {
  const std::string b = io::read_file_bytes(path);
  const auto end = b.find("end_header\n");
  const auto vpos = b.find("element vertex ");
  if (end == std::string::npos || vpos == std::string::npos || b.rfind("ply\n", 0) != 0)
    throw io::IoError(path.string() + ": not a PLY file of run --fuse");
  const std::size_t n = std::stoul(b.substr(vpos + 15));
  const std::size_t stride = 31, start = end + 11;  // 3 float, 3 uchar, 3 float, 1 float
  if (b.size() < start + n * stride) throw io::IoError(path.string() + ": truncated vertex data");
  std::vector<Eigen::Vector3d> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    float xyz[3];
    std::memcpy(xyz, b.data() + start + i * stride, sizeof xyz);
    pts[i] = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    if (oriented) {
      float nrm[3];
      std::memcpy(nrm, b.data() + start + i * stride + 15, sizeof nrm);
      oriented->push_back({pts[i], Eigen::Vector3d(nrm[0], nrm[1], nrm[2])});
    }
  }
  return pts;
}

/// Trajectory file: stamp -> pose, in file order.
std::vector<Eigen::Isometry3d> read_trajectory(const std::filesystem::path& path) {
  std::istringstream in(io::read_file_bytes(path));
  std::vector<Eigen::Isometry3d> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double v[8];
    for (double& x : v)
      if (!(ls >> x)) throw io::IoError(path.string() + ":" + std::to_string(n) + ": malformed TUM line");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(v[7], v[4], v[5], v[6]).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(T);
  }
  return out;
}

/// Ground-truth camera -> world (world = first camera) from the static objects: P_0 * P_t^-1
/// per object seen in both frames; the objects whose estimates agree with the most others
/// (within 1 cm and 3 degrees) are averaged (translations and quaternions), so that an object
/// that moved does not bend the camera.
Eigen::Isometry3d gt_camera(const std::vector<ObjectPose>& first, const std::vector<ObjectPose>& now) {
  std::vector<Eigen::Isometry3d> cand;
  for (const auto& a : first)
    for (const auto& b : now)
      if (a.class_id == b.class_id) cand.push_back(a.T_cam_obj * b.T_cam_obj.inverse());
  if (cand.empty()) throw std::invalid_argument("evaluate_fused: a frame shares no object pose with the first frame");
  auto agree = [](const Eigen::Isometry3d& x, const Eigen::Isometry3d& y) {
    return (x.translation() - y.translation()).norm() <= 0.01 &&
           Eigen::AngleAxisd(x.linear().transpose() * y.linear()).angle() <= 3 * M_PI / 180;
  };
  std::size_t best = 0, best_n = 0;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    std::size_t n = 0;
    for (const auto& c : cand) n += agree(cand[i], c);
    if (n > best_n) best = i, best_n = n;
  }
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector4d q = Eigen::Vector4d::Zero();
  const Eigen::Quaterniond ref(cand[best].linear());
  int n = 0;
  for (const auto& c : cand) {
    if (!agree(cand[best], c)) continue;
    Eigen::Quaterniond qt(c.linear());
    if (qt.coeffs().dot(ref.coeffs()) < 0) qt.coeffs() *= -1;
    q += qt.coeffs();
    t += c.translation();
    ++n;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond qm;
  qm.coeffs() = q / n;
  T.linear() = qm.normalized().toRotationMatrix();
  T.translation() = t / n;
  return T;
}

/// Nearest-neighbour queries within a fixed radius over a hashed grid of cells of that size.
class RadiusGrid {
 public:
  RadiusGrid(const std::vector<Eigen::Vector3d>& pts, double r) : r_(r), pts_(pts) {
    for (std::size_t i = 0; i < pts.size(); ++i) cells_[key(cell(pts[i]))].push_back(i);
  }
  [[nodiscard]] bool any_within(const Eigen::Vector3d& q) const {
    const Eigen::Vector3i c = cell(q);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (std::size_t i : it->second)
            if ((pts_[i] - q).squaredNorm() <= r_ * r_) return true;
        }
    return false;
  }

 private:
  [[nodiscard]] Eigen::Vector3i cell(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / r_)), static_cast<int>(std::floor(p.y() / r_)),
                           static_cast<int>(std::floor(p.z() / r_)));
  }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    auto u = [](int x) { return static_cast<std::uint64_t>(x + (1 << 20)) & 0x1FFFFF; };
    return (u(c.x()) << 42) | (u(c.y()) << 21) | u(c.z());
  }
  double r_;
  const std::vector<Eigen::Vector3d>& pts_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

/// The ground truth of one frame that Eq. (15) segments are sampled in.
struct SegmentView {
  std::size_t frame = 0;
  Eigen::Isometry3d T_cam_world;
  Intrinsics K;
  DepthImage depth;
  LabelImage owner;
};

/// Eq. (15)-(16) of one fused model over the sampled frames (a fixed seed per frame and object).
void add_segment_errors(FusedObjectEval& o, const std::vector<OrientedPoint>& model, const std::vector<SegmentView>& views,
                        const FusedEvalParams& params) {
  double abs_sum = 0, rel_sum = 0;
  for (const auto& v : views) {
    const std::uint64_t seed = params.segments.seed ^ (static_cast<std::uint64_t>(v.frame) << 16) ^
                               static_cast<std::uint64_t>(o.class_id);
    const SegmentErrors e = fused_segment_errors(model, v.T_cam_world, v.K, v.depth, v.owner,
                                                 static_cast<std::uint16_t>(o.class_id), params.segments, seed);
    for (std::size_t i = 0; i < e.rel.size(); ++i) {
      abs_sum += e.abs_m[i];
      rel_sum += e.rel[i];
    }
    o.pairs += e.rel.size();
  }
  if (o.pairs) {
    o.seg_abs_mm = 1000 * abs_sum / static_cast<double>(o.pairs);
    o.seg_rel_pct = 100 * rel_sum / static_cast<double>(o.pairs);
  }
}
constexpr double kMovedM = 0.005, kMovedRad = 2 * M_PI / 180;  // a true pose this far off has moved

struct GtAcc {
  std::map<std::size_t, Eigen::Isometry3d> T_world_obj;  ///< Its true pose per frame (world = first camera).
  std::vector<int> cover;  ///< Covering id per frame where the object is labelled (0 = none).
  std::vector<int> cover_live;  ///< The same with the ids as written in each frame (before later merges).
  std::unordered_map<std::uint64_t, Eigen::Vector3d> seen;  ///< World points, one per 1 mm cell.
};

}  // namespace

void FusedEvalParams::validate() const {
  if (!(radius > 0)) throw std::invalid_argument("FusedEvalParams: radius must be > 0");
  if (pixel_stride < 1) throw std::invalid_argument("FusedEvalParams: pixel_stride must be >= 1");
  if (!(min_cover > 0 && min_cover <= 1)) throw std::invalid_argument("FusedEvalParams: min_cover must be in (0, 1]");
  if (threads < 1) throw std::invalid_argument("FusedEvalParams: threads must be >= 1");
  if (segment_frames < 1) throw std::invalid_argument("FusedEvalParams: segment_frames must be >= 1");
  segments.validate();
}

FusedEvalReport evaluate_fused(const io::SourceOptions& scene, const std::filesystem::path& dir,
                               const FusedEvalParams& params) {
  params.validate();
  auto source = io::open_source(scene);
  const auto models_dir = source->models_dir();
  if (!models_dir) throw std::invalid_argument(source->description() + ": has no object models folder");
  const auto names = source->class_names();
  check_models(*models_dir, names);
  const json objects_json = json::parse(io::read_file_bytes(dir / "objects.json"), nullptr, false);
  if (objects_json.is_discarded() || !objects_json.contains("objects"))
    throw io::IoError((dir / "objects.json").string() + ": not the objects.json of run --fuse");
  const std::vector<Eigen::Isometry3d> traj = read_trajectory(dir / "trajectory.txt");

  // Models merged into another: their id -> the surviving id (identity counts the final IDs).
  std::map<int, int> merged_into;
  for (const auto& o : objects_json["objects"])
    if (o.contains("merged"))
      for (const auto& m : o["merged"]) merged_into[m.value("id", 0)] = o.value("id", 0);
  FusedEvalReport rep;
  rep.scene = scene.path.string();
  rep.recon = dir.string();
  rep.fused_objects = objects_json["objects"].size();
  std::map<int, GtAcc> acc;
  std::map<int, TriangleMesh> meshes;
  std::vector<ObjectPose> first_poses;
  std::vector<Eigen::Vector3d> est, gt;
  std::vector<SegmentView> seg_views;  // Eq. (15): the ground truth of the sampled frames
  const std::size_t seg_stride =
      std::max<std::size_t>(1, (std::min(source->size().value_or(traj.size()), traj.size()) + params.segment_frames - 1) /
                                   params.segment_frames);
  std::size_t t = 0;
  while (auto f = source->next()) {
    if (t >= traj.size()) break;
    if (!f->gt_label || f->gt_poses.empty()) throw std::invalid_argument(f->source + ": no ground-truth labels / poses");
    if (t == 0) first_poses = f->gt_poses;
    const Eigen::Isometry3d T_gt = gt_camera(first_poses, f->gt_poses);
    {
      const Eigen::Quaterniond q(T_gt.linear());
      char line[256];
      std::snprintf(line, sizeof line, "%zu %.7f %.7f %.7f %.7f %.7f %.7f %.7f\n", t, T_gt.translation().x(),
                    T_gt.translation().y(), T_gt.translation().z(), q.x(), q.y(), q.z(), q.w());
      rep.gt_trajectory_tum += line;
    }
    for (const auto& p : f->gt_poses) acc[p.class_id].T_world_obj[t] = T_gt * p.T_cam_obj;
    est.push_back(traj[t].translation());
    gt.push_back(T_gt.translation());
    // Identity: instance image + FID.json object ids.
    const LabelImage inst = io::read_label_png16(dir / (f->id + "-instances.png"));
    const json fj = json::parse(io::read_file_bytes(dir / (f->id + ".json")), nullptr, false);
    if (fj.is_discarded() || !fj.contains("instances")) throw io::IoError((dir / (f->id + ".json")).string() + ": malformed");
    std::map<int, int> obj_of, live_of;  // instance -> final id / id written in that frame
    for (const auto& i : fj["instances"]) {
      const int id = i.value("object_id", 0);
      const auto m = merged_into.find(id);
      obj_of[i.value("id", 0)] = m == merged_into.end() ? id : m->second;
      live_of[i.value("id", 0)] = id;
    }
    const LabelImage& label = *f->gt_label;
    if (!inst.same_size(label)) throw io::IoError((dir / (f->id + "-instances.png")).string() + ": size differs from the label image");
    std::vector<RenderObject> ro;
    for (const auto& p : f->gt_poses) {
      if (!meshes.count(p.class_id)) {
        if (p.class_id < 1 || static_cast<std::size_t>(p.class_id) >= names.size())
          throw std::invalid_argument(f->source + ": class id " + std::to_string(p.class_id) + " without a model");
        meshes[p.class_id] = io::read_obj(*models_dir / names[static_cast<std::size_t>(p.class_id)] / "textured_simple.obj");
      }
      ro.push_back({&meshes[p.class_id], p.T_cam_obj, static_cast<std::uint16_t>(p.class_id)});
    }
    RasterParams rp;
    rp.width = label.width;
    rp.height = label.height;
    const RenderResult r = render(ro, f->intrinsics, rp);
    std::map<int, std::map<int, std::size_t>> votes, votes_live;  // class -> object id -> pixels
    std::map<int, std::size_t> area;
    for (int v = 0; v < label.height; ++v)
      for (int u = 0; u < label.width; ++u) {
        const int c = label.at(u, v);
        if (c == 0) continue;
        ++area[c];
        const auto it = obj_of.find(inst.at(u, v));
        if (inst.at(u, v) != 0 && it != obj_of.end() && it->second > 0) {
          ++votes[c][it->second];
          ++votes_live[c][live_of[inst.at(u, v)]];
        }
        if (u % params.pixel_stride || v % params.pixel_stride || r.owner.at(u, v) != c) continue;
        Eigen::Vector3d w = T_gt * backproject(f->intrinsics, u, v, r.depth.at(u, v));
        // An object that has moved: its surface is compared where it stood when first seen.
        const auto& W = acc[c].T_world_obj;
        if (!W.empty() && W.count(t)) {
          const Eigen::Isometry3d back = W.begin()->second * W.at(t).inverse();
          if (back.translation().norm() > kMovedM || Eigen::AngleAxisd(back.linear()).angle() > kMovedRad) w = back * w;
        }
        const auto k = [&](double x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x * 1000)) + (1 << 20)) & 0x1FFFFF; };
        acc[c].seen.emplace((k(w.x()) << 42) | (k(w.y()) << 21) | k(w.z()), w);
      }
    if (t % seg_stride == 0) seg_views.push_back({t, T_gt.inverse(), f->intrinsics, r.depth, r.owner});
    for (const auto& [c, n] : area) {
      auto covering = [&](const std::map<int, std::size_t>& vs) {
        int best = 0;
        std::size_t bn = 0;
        for (const auto& [id, cnt] : vs)
          if (cnt > bn) best = id, bn = cnt;
        return static_cast<double>(bn) >= params.min_cover * static_cast<double>(n) ? best : 0;
      };
      acc[c].cover.push_back(covering(votes[c]));
      acc[c].cover_live.push_back(covering(votes_live[c]));
    }
    ++t;
  }
  rep.frames = t;
  if (t == 0) throw std::runtime_error(dir.string() + ": no frames to evaluate");
  if (t >= 3) {  // Horn: rigid alignment of the positions
    Eigen::Matrix3Xd A(3, static_cast<Eigen::Index>(t)), B(3, static_cast<Eigen::Index>(t));
    for (std::size_t i = 0; i < t; ++i) {
      A.col(static_cast<Eigen::Index>(i)) = est[i];
      B.col(static_cast<Eigen::Index>(i)) = gt[i];
    }
    const Eigen::Matrix4d S = Eigen::umeyama(A, B, false);
    double sq = 0;
    for (std::size_t i = 0; i < t; ++i) {
      const double e = (S.topLeftCorner<3, 3>() * est[i] + S.topRightCorner<3, 1>() - gt[i]).norm();
      sq += e * e;
      rep.ate_max_m = std::max(rep.ate_max_m, e);
    }
    rep.ate_rmse_m = std::sqrt(sq / static_cast<double>(t));
  }
  std::size_t with_model = 0, with_segments = 0;
  for (auto& [c, a] : acc) {
    if (a.cover.empty()) continue;  // posed but never labelled
    FusedObjectEval o;
    o.class_id = c;
    o.class_name = static_cast<std::size_t>(c) < names.size() ? names[static_cast<std::size_t>(c)] : "";
    o.frames_seen = a.cover.size();
    std::map<int, std::size_t> count;
    int prev = 0;
    for (int id : a.cover) {
      if (id == 0) continue;
      ++o.frames_covered;
      if (!count[id]++) o.ids.push_back(id);
      if (prev != 0 && id != prev) ++o.switches;
      prev = id;
    }
    for (const auto& [id, n] : count)
      if (o.fused_id == 0 || n > count[o.fused_id]) o.fused_id = id;
    std::set<int> live;
    prev = 0;
    for (int id : a.cover_live) {
      if (id == 0) continue;
      live.insert(id);
      if (prev != 0 && id != prev) ++o.switches_live;
      prev = id;
    }
    o.ids_live = live.size();
    if (o.fused_id > 0) {
      std::vector<OrientedPoint> oriented;
      const auto pts = read_fused_points(dir / "objects" / (std::to_string(o.fused_id) + ".ply"), &oriented);
      o.points = pts.size();
      if (!a.T_world_obj.empty() && !pts.empty() && meshes.count(c)) {
        const Eigen::Isometry3d W0 = a.T_world_obj.begin()->second;  // where it stood when first seen
        MeshDistanceParams mp;
        mp.threads = params.threads;
        const MeshDistance md(meshes[c], W0, mp);
        std::vector<double> d = md.distances(pts);
        for (double x : d) o.mean_mm += 1000 * x / static_cast<double>(d.size());
        std::sort(d.begin(), d.end());
        o.p95_mm = 1000 * d[std::min(d.size() - 1, d.size() * 95 / 100)];
        const RadiusGrid grid(pts, params.radius);
        std::size_t near = 0;
        for (const auto& [k, w] : a.seen) near += grid.any_within(w);
        o.completeness = a.seen.empty() ? 0 : static_cast<double>(near) / static_cast<double>(a.seen.size());
        // Pose track (objects.json poses, object -> world) against the true motion since first seen.
        for (const auto& [fr, Wt] : a.T_world_obj) {
          const Eigen::Isometry3d G = Wt * W0.inverse();
          o.moved = o.moved || G.translation().norm() > kMovedM || Eigen::AngleAxisd(G.linear()).angle() > kMovedRad;
        }
        for (const auto& jo : objects_json["objects"]) {
          if (jo.value("id", 0) != o.fused_id) continue;
          o.fused_moving = jo.value("moving", false);
          if (!jo.contains("poses")) break;
          Eigen::Vector3d m = Eigen::Vector3d::Zero();
          for (const auto& v : meshes[c].vertices) m += v.cast<double>() / static_cast<double>(meshes[c].vertices.size());
          m = W0 * m;
          for (const auto& jp : jo["poses"]) {
            const std::size_t fr = jp.value("frame", std::size_t{0});
            const auto T = jp.at("T").get<std::vector<double>>();
            if (T.size() != 7 || !a.T_world_obj.count(fr)) continue;
            Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
            E.linear() = Eigen::Quaterniond(T[6], T[3], T[4], T[5]).normalized().toRotationMatrix();
            E.translation() = Eigen::Vector3d(T[0], T[1], T[2]);
            const double e = 1000 * (E * m - a.T_world_obj.at(fr) * W0.inverse() * m).norm();
            o.track_mean_mm += e;
            o.track_max_mm = std::max(o.track_max_mm, e);
            ++o.track_frames;
          }
          if (o.track_frames) o.track_mean_mm /= static_cast<double>(o.track_frames);
          break;
        }
        rep.mean_mm += o.mean_mm;
        rep.p95_mm += o.p95_mm;
        rep.completeness += o.completeness;
        ++with_model;
        add_segment_errors(o, oriented, seg_views, params);
        if (o.pairs) {
          rep.seg_abs_mm += o.seg_abs_mm;
          rep.seg_rel_pct += o.seg_rel_pct;
          ++with_segments;
        }
      }
    }
    rep.objects.push_back(o);
  }
  if (with_model) {
    rep.mean_mm /= static_cast<double>(with_model);
    rep.p95_mm /= static_cast<double>(with_model);
    rep.completeness /= static_cast<double>(with_model);
  }
  if (with_segments) {
    rep.seg_abs_mm /= static_cast<double>(with_segments);
    rep.seg_rel_pct /= static_cast<double>(with_segments);
  }
  return rep;
}

std::string FusedEvalReport::to_markdown() const {
  std::ostringstream s;
  char b[512];
  std::snprintf(b, sizeof b, "# Fused evaluation\n\nscene `%s`, recon `%s`, %zu frames, %zu fused objects\n\n", scene.c_str(),
                recon.c_str(), frames, fused_objects);
  s << b;
  std::snprintf(b, sizeof b, "ATE (Horn-aligned RMSE of camera positions): %.2f mm (max %.2f mm)\n\n", 1000 * ate_rmse_m,
                1000 * ate_max_m);
  s << b << "| object | fused id | ids | switches | live ids / switches | frames covered / labelled | points | accuracy mean / p95 (mm) | completeness (%) |\n"
    << "|---|---:|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& o : objects) {
    std::string ids;
    for (int i : o.ids) ids += (ids.empty() ? "" : ",") + std::to_string(i);
    std::snprintf(b, sizeof b, "| %s | %d | %s | %zu | %zu / %zu | %zu / %zu | %zu | %.2f / %.2f | %.1f |\n", o.class_name.c_str(),
                  o.fused_id, ids.c_str(), o.switches, o.ids_live, o.switches_live, o.frames_covered, o.frames_seen, o.points, o.mean_mm, o.p95_mm,
                  100 * o.completeness);
    s << b;
  }
  std::snprintf(b, sizeof b, "| **mean** | | | | | | | %.2f / %.2f | %.1f |\n", mean_mm, p95_mm, 100 * completeness);
  s << b;
  s << "\nEq. (15)-(16) on the fused models (segments between visible fused points near the object's contour, "
       "seen from the ground-truth cameras):\n\n| object | segments | mean abs (mm) | Err (%) |\n|---|---:|---:|---:|\n";
  for (const auto& o : objects) {
    std::snprintf(b, sizeof b, "| %s | %zu | %.2f | %.2f |\n", o.class_name.c_str(), o.pairs, o.seg_abs_mm, o.seg_rel_pct);
    s << b;
  }
  std::snprintf(b, sizeof b, "| **mean** | | %.2f | %.2f |\n", seg_abs_mm, seg_rel_pct);
  s << b;
  for (const auto& o : objects) {
    if (!o.moved && !o.fused_moving) continue;
    std::snprintf(b, sizeof b, "\n%s: %s, fused id %d %s; pose track error %.2f mm mean, %.2f mm max over %zu frames\n",
                  o.class_name.c_str(), o.moved ? "moved" : "static", o.fused_id,
                  o.fused_moving ? "marked moving" : "not marked moving", o.track_mean_mm, o.track_max_mm, o.track_frames);
    s << b;
  }
  return s.str();
}

std::string FusedEvalReport::to_json() const {
  json objs = json::array();
  for (const auto& o : objects)
    objs.push_back({{"class_id", o.class_id}, {"class_name", o.class_name}, {"fused_id", o.fused_id}, {"ids", o.ids},
                    {"switches", o.switches}, {"ids_live", o.ids_live}, {"switches_live", o.switches_live}, {"frames_covered", o.frames_covered}, {"frames_labelled", o.frames_seen},
                    {"points", o.points}, {"accuracy_mean_mm", o.mean_mm}, {"accuracy_p95_mm", o.p95_mm},
                    {"completeness", o.completeness}, {"segments", o.pairs}, {"seg_abs_mm", o.seg_abs_mm},
                    {"seg_rel_pct", o.seg_rel_pct}, {"moved", o.moved}, {"fused_moving", o.fused_moving},
                    {"track_frames", o.track_frames}, {"track_mean_mm", o.track_mean_mm}, {"track_max_mm", o.track_max_mm}});
  json j{{"scene", scene}, {"recon", recon}, {"frames", frames}, {"fused_objects", fused_objects},
         {"ate_rmse_m", ate_rmse_m}, {"ate_max_m", ate_max_m}, {"objects", objs},
         {"mean", {{"accuracy_mean_mm", mean_mm}, {"accuracy_p95_mm", p95_mm}, {"completeness", completeness},
                   {"seg_abs_mm", seg_abs_mm}, {"seg_rel_pct", seg_rel_pct}}}};
  return j.dump(2) + "\n";
}

}  // namespace objrecon::eval
