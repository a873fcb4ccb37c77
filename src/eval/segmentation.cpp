#include "objrecon/eval/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace objrecon::eval {

namespace {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void require_iou(double iou, const char* fn, const char* name) {
  if (!(iou > 0 && iou <= 1)) {
    std::ostringstream os;
    os << fn << ": " << name << " must be in (0, 1], got " << iou;
    throw std::invalid_argument(os.str());
  }
}

double ratio(double num, std::size_t den) { return den ? num / static_cast<double>(den) : kNoValue; }

/// One detection of mask_ap before ranking.
struct Detection {
  double score;
  std::size_t frame;
  std::uint16_t id;
  int key;  ///< Class id (class-aware) or 0.
  bool tp;
};

/// Assigns the predictions of one frame to its GT objects in decreasing score (see mask_ap).
void assign_frame(const FrameOverlaps& f, std::size_t frame_index, double iou, bool class_aware,
                  std::vector<Detection>& out) {
  std::vector<std::size_t> order(f.predictions.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const PredictedMask& pa = f.predictions[a];
    const PredictedMask& pb = f.predictions[b];
    if (pa.score != pb.score) return pa.score > pb.score;
    return pa.id < pb.id;
  });
  std::vector<bool> taken(f.gt_classes.size(), false);
  for (const std::size_t p : order) {
    const PredictedMask& pred = f.predictions[p];
    std::size_t best = f.gt_classes.size();
    double best_iou = 0;
    for (std::size_t g = 0; g < f.gt_classes.size(); ++g) {
      if (taken[g] || (class_aware && f.gt_classes[g] != pred.class_id)) continue;
      const double v = f.iou[p][g];
      if (v >= iou && (best == f.gt_classes.size() || v > best_iou)) {
        best = g;
        best_iou = v;
      }
    }
    const bool tp = best < f.gt_classes.size();
    if (tp) taken[best] = true;
    out.push_back({pred.score, frame_index, pred.id, class_aware ? pred.class_id : 0, tp});
  }
}

}  // namespace

void SegmentationParams::validate() const {
  require_iou(match_iou, "SegmentationParams", "match_iou");
  require_iou(ap_iou, "SegmentationParams", "ap_iou");
  require(recall_points >= 2, "SegmentationParams: recall_points must be >= 2, got " + std::to_string(recall_points));
}

FrameOverlaps frame_overlaps(std::string frame_id, const LabelImage& predicted, const std::vector<ReconInstance>& meta,
                             const LabelImage& gt_label, const std::vector<std::uint16_t>& gt_classes) {
  if (!predicted.same_size(gt_label)) {
    std::ostringstream os;
    os << "frame_overlaps: frame " << frame_id << ": the predicted and GT label images are " << predicted.width
       << "x" << predicted.height << " and " << gt_label.width << "x" << gt_label.height;
    throw std::invalid_argument(os.str());
  }
  FrameOverlaps out;
  out.frame_id = std::move(frame_id);
  out.gt_classes = gt_classes;
  std::sort(out.gt_classes.begin(), out.gt_classes.end());
  out.gt_classes.erase(std::unique(out.gt_classes.begin(), out.gt_classes.end()), out.gt_classes.end());
  require(out.gt_classes.empty() || out.gt_classes.front() != 0,
          "frame_overlaps: frame " + out.frame_id + ": GT class 0 is the background, not an object");

  constexpr std::size_t kIds = 65536;
  std::vector<int> gt_index(kIds, -1);
  for (std::size_t g = 0; g < out.gt_classes.size(); ++g) gt_index[out.gt_classes[g]] = static_cast<int>(g);
  std::vector<std::size_t> pred_area(kIds, 0);
  out.gt_area.assign(out.gt_classes.size(), 0);
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    ++pred_area[predicted.data[i]];
    const int g = gt_index[gt_label.data[i]];
    if (g >= 0) ++out.gt_area[static_cast<std::size_t>(g)];
  }
  std::map<std::uint16_t, const ReconInstance*> meta_of;
  for (const auto& m : meta) meta_of.emplace(m.id, &m);
  std::vector<int> pred_index(kIds, -1);
  for (std::size_t id = 1; id < kIds; ++id) {
    if (!pred_area[id]) continue;
    PredictedMask p;
    p.id = static_cast<std::uint16_t>(id);
    p.area = pred_area[id];
    if (const auto it = meta_of.find(p.id); it != meta_of.end()) {
      p.class_id = it->second->class_id;
      p.score = std::isfinite(it->second->score) ? it->second->score : 0.0;
    }
    pred_index[id] = static_cast<int>(out.predictions.size());
    out.predictions.push_back(p);
  }
  std::vector<std::vector<std::size_t>> inter(out.predictions.size(), std::vector<std::size_t>(out.gt_classes.size(), 0));
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    const int p = pred_index[predicted.data[i]];
    const int g = gt_index[gt_label.data[i]];
    if (p >= 0 && g >= 0) ++inter[static_cast<std::size_t>(p)][static_cast<std::size_t>(g)];
  }
  out.iou.assign(out.predictions.size(), std::vector<double>(out.gt_classes.size(), 0.0));
  for (std::size_t p = 0; p < out.predictions.size(); ++p) {
    for (std::size_t g = 0; g < out.gt_classes.size(); ++g) {
      const std::size_t n = inter[p][g];
      if (n) out.iou[p][g] = static_cast<double>(n) / static_cast<double>(out.gt_area[g] + out.predictions[p].area - n);
    }
  }
  return out;
}

void SegmentationCounts::add(const SegmentationCounts& o) {
  gt_objects += o.gt_objects;
  predictions += o.predictions;
  matched += o.matched;
  class_correct += o.class_correct;
  matched_iou_sum += o.matched_iou_sum;
}

double SegmentationCounts::mean_iou_matched() const { return ratio(matched_iou_sum, matched); }
double SegmentationCounts::mean_iou_all() const { return ratio(matched_iou_sum, gt_objects); }
double SegmentationCounts::class_accuracy() const { return ratio(static_cast<double>(class_correct), matched); }
double SegmentationCounts::precision() const { return ratio(static_cast<double>(matched), predictions); }
double SegmentationCounts::recall() const { return ratio(static_cast<double>(matched), gt_objects); }

FrameSegmentation match_frame(const FrameOverlaps& f, double match_iou) {
  require_iou(match_iou, "match_frame", "match_iou");
  std::vector<std::tuple<double, std::uint16_t, std::uint16_t, std::size_t, std::size_t>> cand;  // iou, gt, id, g, p
  for (std::size_t p = 0; p < f.predictions.size(); ++p) {
    for (std::size_t g = 0; g < f.gt_classes.size(); ++g) {
      if (f.iou[p][g] > 0 && f.iou[p][g] >= match_iou) cand.emplace_back(f.iou[p][g], f.gt_classes[g], f.predictions[p].id, g, p);
    }
  }
  std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) > std::get<0>(b);
    return std::make_pair(std::get<1>(a), std::get<2>(a)) < std::make_pair(std::get<1>(b), std::get<2>(b));
  });
  FrameSegmentation out;
  out.frame_id = f.frame_id;
  out.objects.resize(f.gt_classes.size());
  for (std::size_t g = 0; g < f.gt_classes.size(); ++g) out.objects[g].gt_class = f.gt_classes[g];
  std::vector<bool> used(f.predictions.size(), false);
  for (const auto& [iou, gt, id, g, p] : cand) {
    if (out.objects[g].pred_id != 0 || used[p]) continue;
    used[p] = true;
    out.objects[g].pred_id = id;
    out.objects[g].pred_class = f.predictions[p].class_id;
    out.objects[g].iou = iou;
  }
  SegmentationCounts& c = out.counts;
  c.gt_objects = f.gt_classes.size();
  c.predictions = f.predictions.size();
  for (const GtMatch& m : out.objects) {
    if (m.pred_id == 0) continue;
    ++c.matched;
    c.matched_iou_sum += m.iou;
    if (m.pred_class == m.gt_class) ++c.class_correct;
  }
  return out;
}

double interpolated_ap(std::vector<RankedDetection> detections, std::size_t gt_count, int recall_points) {
  require(recall_points >= 2, "interpolated_ap: recall_points must be >= 2, got " + std::to_string(recall_points));
  const auto tps = static_cast<std::size_t>(
      std::count_if(detections.begin(), detections.end(), [](const RankedDetection& d) { return d.true_positive; }));
  require(tps <= gt_count, "interpolated_ap: " + std::to_string(tps) + " true positives for " +
                               std::to_string(gt_count) + " GT objects");
  if (gt_count == 0) return kNoValue;
  std::stable_sort(detections.begin(), detections.end(),
                   [](const RankedDetection& a, const RankedDetection& b) { return a.score > b.score; });
  const std::size_t n = detections.size();
  std::vector<double> precision(n), recall(n);
  std::size_t tp = 0;
  for (std::size_t i = 0; i < n; ++i) {
    tp += detections[i].true_positive ? 1 : 0;
    precision[i] = static_cast<double>(tp) / static_cast<double>(i + 1);
    recall[i] = static_cast<double>(tp) / static_cast<double>(gt_count);
  }
  for (std::size_t i = n; i-- > 1;) precision[i - 1] = std::max(precision[i - 1], precision[i]);
  double sum = 0;
  for (int r = 0; r < recall_points; ++r) {
    const double threshold = static_cast<double>(r) / static_cast<double>(recall_points - 1);
    const auto it = std::lower_bound(recall.begin(), recall.end(), threshold);
    if (it != recall.end()) sum += precision[static_cast<std::size_t>(it - recall.begin())];
  }
  return sum / static_cast<double>(recall_points);
}

ApResult mask_ap(const std::vector<FrameOverlaps>& frames, double iou, bool class_aware, int recall_points) {
  require_iou(iou, "mask_ap", "iou");
  require(recall_points >= 2, "mask_ap: recall_points must be >= 2, got " + std::to_string(recall_points));
  std::vector<Detection> dets;
  std::map<int, std::size_t> gt_count;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (const std::uint16_t c : frames[f].gt_classes) ++gt_count[class_aware ? c : 0];
    assign_frame(frames[f], f, iou, class_aware, dets);
  }
  std::sort(dets.begin(), dets.end(), [](const Detection& a, const Detection& b) {
    if (a.score != b.score) return a.score > b.score;
    return std::make_pair(a.frame, a.id) < std::make_pair(b.frame, b.id);
  });
  ApResult out;
  double sum = 0;
  for (const auto& [key, n_gt] : gt_count) {
    ClassAp c;
    c.class_id = key;
    c.gt_objects = n_gt;
    std::vector<RankedDetection> ranked;
    for (const Detection& d : dets) {
      if (d.key != key) continue;
      ranked.push_back({d.score, d.tp});
      c.true_positives += d.tp ? 1 : 0;
    }
    c.detections = ranked.size();
    c.ap = interpolated_ap(std::move(ranked), n_gt, recall_points);
    sum += c.ap;
    out.classes.push_back(c);
  }
  if (!out.classes.empty()) out.ap = sum / static_cast<double>(out.classes.size());
  return out;
}

SegmentationReport evaluate_segmentation(const std::vector<FrameOverlaps>& frames, const SegmentationParams& params,
                                         const std::vector<std::string>& class_names) {
  params.validate();
  SegmentationReport r;
  r.params = params;
  for (const FrameOverlaps& f : frames) {
    r.frames.push_back(match_frame(f, params.match_iou));
    r.totals.add(r.frames.back().counts);
    for (const PredictedMask& p : f.predictions) r.class_agnostic = r.class_agnostic && p.class_id <= 0;
  }
  r.ap = mask_ap(frames, params.ap_iou, true, params.recall_points);
  r.ap_agnostic = mask_ap(frames, params.ap_iou, false, params.recall_points);
  for (ClassAp& c : r.ap.classes) {
    if (c.class_id > 0 && static_cast<std::size_t>(c.class_id) < class_names.size()) c.name = class_names[c.class_id];
  }
  return r;
}

}  // namespace objrecon::eval
