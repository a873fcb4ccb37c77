#include "objrecon/eval/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "objrecon/eval/distance_transform.hpp"
#include "objrecon/eval/recon_reader.hpp"
#include "objrecon/eval/segmentation.hpp"
#include "objrecon/io/mesh_io.hpp"

namespace objrecon::eval {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

struct Model {
  TriangleMesh mesh;
  MeshDistance distance;
  Model(TriangleMesh m, int threads)
      : mesh(std::move(m)), distance(mesh, Eigen::Isometry3d::Identity(), MeshDistanceParams{4, threads}) {}
};

/// Meshes by class id, read on first use.
class ModelCache {
 public:
  ModelCache(std::filesystem::path dir, std::vector<std::string> names, int threads)
      : dir_(std::move(dir)), names_(std::move(names)), threads_(threads) {}
  const Model& get(int class_id) {
    auto it = models_.find(class_id);
    if (it != models_.end()) return *it->second;
    if (class_id <= 0 || static_cast<std::size_t>(class_id) >= names_.size() || names_[class_id].empty()) {
      throw std::invalid_argument("evaluate: no class name for class id " + std::to_string(class_id) + " (" +
                                  std::to_string(names_.empty() ? 0 : names_.size() - 1) + " classes known)");
    }
    auto m = std::make_unique<Model>(io::read_obj(dir_ / names_[class_id] / "textured_simple.obj"), threads_);
    return *models_.emplace(class_id, std::move(m)).first->second;
  }
  [[nodiscard]] const std::string& name(int class_id) const { return names_.at(class_id); }

 private:
  std::filesystem::path dir_;
  std::vector<std::string> names_;
  int threads_;
  std::map<int, std::unique_ptr<Model>> models_;
};

struct MeanAcc {
  double sum = 0;
  std::size_t n = 0;
  void add(double x) {
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  }
  [[nodiscard]] double mean() const { return n ? sum / static_cast<double>(n) : kNaN; }
};

/// Everything gathered for one class over the frames.
struct ObjectAcc {
  std::size_t frames = 0, matched = 0;
  double iou_sum = 0;
  MeanAcc w, k;
  std::vector<double> seg_abs, seg_rel, p2s;
  std::size_t visible = 0, covered = 0;
  std::map<std::string, MeanAcc> stage_ms;
};

double mean_of(const std::vector<double>& v) {
  return v.empty() ? kNaN : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

ObjectRow finish(std::uint16_t class_id, const std::string& name, const ObjectAcc& a, const EvalParams& p) {
  ObjectRow r;
  r.class_id = class_id;
  r.name = name;
  r.frames = a.frames;
  r.matched = a.matched;
  r.w = a.w.mean();
  r.k = a.k.mean();
  r.pairs = a.seg_abs.size();
  r.seg_abs_mm = 1000 * mean_of(a.seg_abs);
  r.seg_rel_pct = 100 * mean_of(a.seg_rel);
  r.points = a.p2s.size();
  const Summary s = summarize(a.p2s);
  r.p2s_mean_mm = 1000 * s.mean;
  r.p2s_median_mm = 1000 * s.median;
  r.p2s_p95_mm = 1000 * s.p95;
  if (!a.p2s.empty()) {
    r.p2s_max_mm = 1000 * *std::max_element(a.p2s.begin(), a.p2s.end());
    const auto far = std::count_if(a.p2s.begin(), a.p2s.end(), [&](double d) { return d > p.far_threshold_m; });
    r.far_pct = 100.0 * static_cast<double>(far) / static_cast<double>(a.p2s.size());
  }
  if (a.visible) r.coverage_pct = 100.0 * static_cast<double>(a.covered) / static_cast<double>(a.visible);
  if (a.frames) r.iou = a.iou_sum / static_cast<double>(a.frames);
  for (const auto& [key, m] : a.stage_ms) r.stage_ms[key] = m.mean();
  return r;
}

/// Mean over objects of each metric; counts are summed.
ObjectRow mean_row(const std::vector<ObjectRow>& rows) {
  ObjectRow m;
  m.name = "Mean";
  MeanAcc w, k, sa, sr, pm, pmed, p95, far, cov, iou;
  std::map<std::string, MeanAcc> st;
  for (const auto& r : rows) {
    m.frames += r.frames;
    m.matched += r.matched;
    m.pairs += r.pairs;
    m.points += r.points;
    w.add(r.w), k.add(r.k), sa.add(r.seg_abs_mm), sr.add(r.seg_rel_pct), pm.add(r.p2s_mean_mm);
    pmed.add(r.p2s_median_mm), p95.add(r.p2s_p95_mm), far.add(r.far_pct), cov.add(r.coverage_pct), iou.add(r.iou);
    for (const auto& [key, v] : r.stage_ms) st[key].add(v);
    if (std::isfinite(r.p2s_max_mm) && !(r.p2s_max_mm <= m.p2s_max_mm)) m.p2s_max_mm = r.p2s_max_mm;
  }
  m.w = w.mean(), m.k = k.mean(), m.seg_abs_mm = sa.mean(), m.seg_rel_pct = sr.mean(), m.p2s_mean_mm = pm.mean();
  m.p2s_median_mm = pmed.mean(), m.p2s_p95_mm = p95.mean(), m.far_pct = far.mean(), m.coverage_pct = cov.mean();
  m.iou = iou.mean();
  for (const auto& [key, v] : st) m.stage_ms[key] = v.mean();
  return m;
}

/// Evaluates one frame into the per-class accumulators and the report's frame rows.
void evaluate_frame(const Frame& frame, const ReconFrame& rec, ModelCache& models, const EvalParams& params,
                    std::map<std::uint16_t, ObjectAcc>& acc, EvalReport& report,
                    std::vector<FrameOverlaps>& overlaps) {
  const LabelImage& label = *frame.gt_label;
  const int W = label.width, H = label.height;
  std::vector<const TriangleMesh*> meshes;
  for (const auto& pose : frame.gt_poses) meshes.push_back(&models.get(pose.class_id).mesh);
  const RenderResult gt = render_ground_truth(frame, meshes, W, H);

  std::vector<std::size_t> area(65536, 0);
  for (auto c : label.data) ++area[c];
  std::vector<std::uint16_t> classes;
  std::map<std::uint16_t, const ObjectPose*> pose_of;
  for (const auto& pose : frame.gt_poses) {
    const auto c = static_cast<std::uint16_t>(pose.class_id);
    if (area[c] > 0 && !pose_of.count(c)) {
      classes.push_back(c);
      pose_of[c] = &pose;
    }
  }
  std::sort(classes.begin(), classes.end());
  const Matching matching = match_instances(rec.instances, label, classes, params.match_iou);
  report.unmatched_predictions += matching.unmatched_predictions;
  overlaps.push_back(frame_overlaps(frame.id, rec.instances, rec.meta, label, classes));

  for (const Match& m : matching.objects) {
    ObjectAcc& a = acc[m.class_id];
    ++a.frames;
    a.iou_sum += m.iou;
    FrameObjectRow row;
    row.frame_id = frame.id;
    row.class_id = m.class_id;
    row.pred_id = m.pred_id;
    row.iou = m.iou;
    std::vector<ObjectPoint> pts;
    if (m.pred_id != 0) {
      for (const auto& p : rec.points) {
        if (p.instance == m.pred_id) pts.push_back(p);
      }
    }
    const Coverage cov = coverage(pts, gt.owner, m.class_id, params.coverage_radius_px);
    a.visible += cov.visible;
    a.covered += cov.covered;
    row.coverage_pct = 100.0 * cov.ratio();
    if (m.pred_id != 0) {
      ++a.matched;
      MaskImage mask(W, H, 0);
      for (std::size_t i = 0; i < mask.size(); ++i) mask.data[i] = rec.instances.data[i] == m.pred_id;
      const std::uint64_t seed =
          splitmix64(params.seed ^ splitmix64((static_cast<std::uint64_t>(frame.index) << 16) | m.class_id));
      const SegmentErrors seg = segment_length_errors(pts, contour_band(mask, params.contour_band_px), gt.depth,
                                                      gt.owner, m.class_id, frame.intrinsics, params, seed);
      a.seg_abs.insert(a.seg_abs.end(), seg.abs_m.begin(), seg.abs_m.end());
      a.seg_rel.insert(a.seg_rel.end(), seg.rel.begin(), seg.rel.end());
      for (const double e : seg.rel) report.seg_rel_hist_pct.add(100 * e);
      row.pairs = seg.rel.size();
      row.seg_abs_mm = 1000 * mean_of(seg.abs_m);
      row.seg_rel_pct = 100 * mean_of(seg.rel);
      const std::vector<double> d =
          point_to_surface(pts, models.get(m.class_id).distance, pose_of.at(m.class_id)->T_cam_obj);
      a.p2s.insert(a.p2s.end(), d.begin(), d.end());
      for (const double x : d) report.p2s_hist_mm.add(1000 * x);
      row.points = d.size();
      row.p2s_mean_mm = 1000 * mean_of(d);
      const auto it = std::find_if(rec.meta.begin(), rec.meta.end(),
                                   [&](const ReconInstance& r) { return r.id == m.pred_id; });
      if (it != rec.meta.end()) {
        a.w.add(it->w);
        a.k.add(it->k);
      }
      const auto& ms = (it != rec.meta.end() && !it->stage_ms.empty()) ? it->stage_ms : rec.stage_ms;
      for (const auto& [key, v] : ms) a.stage_ms[key].add(v);
    }
    report.per_frame.push_back(row);
  }
}

}  // namespace

RenderResult render_ground_truth(const Frame& frame, const std::vector<const TriangleMesh*>& meshes, int width,
                                 int height) {
  if (meshes.size() != frame.gt_poses.size()) {
    throw std::invalid_argument("render_ground_truth: " + std::to_string(meshes.size()) + " meshes for " +
                                std::to_string(frame.gt_poses.size()) + " poses");
  }
  std::vector<RenderObject> objects;
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const int c = frame.gt_poses[i].class_id;
    if (c < 1 || c > 65535) {
      throw std::invalid_argument("render_ground_truth: class id " + std::to_string(c) + " out of 1..65535");
    }
    objects.push_back({meshes[i], frame.gt_poses[i].T_cam_obj, static_cast<std::uint16_t>(c)});
  }
  RasterParams rp;
  rp.width = width;
  rp.height = height;
  return render(objects, frame.intrinsics, rp);
}

EvalReport evaluate(const io::SourceOptions& scene, const std::filesystem::path& recon_dir, const EvalParams& params,
                    const ProgressFn& progress) {
  params.validate();
  if (!std::filesystem::is_directory(recon_dir)) {
    throw io::IoError(recon_dir.string() + ": reconstruction folder does not exist");
  }
  auto source = io::open_source(scene);
  const auto models_dir = source->models_dir();
  if (!models_dir) throw std::invalid_argument(source->description() + ": has no object models folder");
  const auto total = source->size();
  if (!total) throw std::invalid_argument(source->description() + ": a live source cannot be evaluated");
  ModelCache models(*models_dir, source->class_names(), params.threads);
  check_inputs(recon_dir, models_dir, source->class_names());

  EvalReport report;
  report.scene = scene.path.string();
  report.recon = recon_dir.string();
  report.params = params;
  std::map<std::uint16_t, ObjectAcc> acc;
  std::map<std::string, MeanAcc> frame_ms;
  std::vector<FrameOverlaps> overlaps;
  std::size_t done = 0;
  while (auto frame = source->next()) {
    if (!has_recon_frame(recon_dir, frame->id)) {
      ++report.frames_without_recon;
    } else {
      if (!frame->gt_label || frame->gt_poses.empty()) {
        throw std::invalid_argument(frame->source + ": frame " + frame->id + " has no ground-truth labels / poses");
      }
      const ReconFrame rec = read_recon_frame(recon_dir, frame->id, frame->gt_label->width, frame->gt_label->height);
      evaluate_frame(*frame, rec, models, params, acc, report, overlaps);
      for (const auto& [key, v] : rec.stage_ms) frame_ms[key].add(v);
      ++report.frames_evaluated;
    }
    if (progress) progress(++done, *total);
  }
  if (report.frames_evaluated == 0) {
    throw std::runtime_error(recon_dir.string() + ": no reconstructed frame of " + source->description() +
                             " (expected FID.json, FID.ply, FID-instances.png)");
  }
  for (const auto& [c, a] : acc) report.objects.push_back(finish(c, models.name(c), a, params));
  report.mean = mean_row(report.objects);
  for (const auto& [key, m] : frame_ms) report.stage_ms[key] = m.mean();
  SegmentationParams seg;
  seg.match_iou = params.match_iou;
  report.segmentation = evaluate_segmentation(overlaps, seg, source->class_names());
  return report;
}

}  // namespace objrecon::eval
