#include "objrecon/eval/report.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "number_format.hpp"
#include "segmentation_json.hpp"

namespace objrecon::eval {

namespace {

using nlohmann::json;

using detail::fmt;
using detail::num;

/// Stage-time columns of Table 4 (segment, vjtr, bcc_drop), those that the frames have.
std::vector<std::string> stage_columns(const EvalReport& r) {
  std::vector<std::string> cols;
  for (const char* k : {"segment", "vjtr", "bcc_drop"}) {
    bool any = r.stage_ms.count(k) > 0;
    for (const auto& o : r.objects) any = any || o.stage_ms.count(k) > 0;
    if (any) cols.emplace_back(k);
  }
  return cols;
}

std::string md_row(const ObjectRow& o, const std::vector<std::string>& stages) {
  std::ostringstream os;
  os << "| " << o.name << " | " << fmt(o.w, 1) << " | " << fmt(o.k, 1) << " | " << fmt(o.seg_abs_mm, 2) << " | "
     << fmt(o.seg_rel_pct, 2) << " | " << fmt(o.p2s_mean_mm, 2) << " / " << fmt(o.p2s_median_mm, 2) << " / "
     << fmt(o.p2s_p95_mm, 2) << " | " << fmt(o.far_pct, 1) << " | " << fmt(o.coverage_pct, 1) << " | "
     << fmt(o.iou, 3) << " |";
  for (const auto& s : stages) {
    const auto it = o.stage_ms.find(s);
    os << " " << (it == o.stage_ms.end() ? "-" : fmt(it->second, 2)) << " |";
  }
  return os.str();
}

json hist_json(const Histogram& h) {
  return {{"lo", h.lo}, {"bin_width", h.bin_width}, {"counts", h.counts}, {"overflow", h.overflow},
          {"underflow", h.underflow}};
}

json row_json(const ObjectRow& o) {
  json j = {{"class_id", o.class_id},
            {"name", o.name},
            {"frames", o.frames},
            {"matched_frames", o.matched},
            {"w", num(o.w)},
            {"k", num(o.k)},
            {"pairs", o.pairs},
            {"seg_abs_mm", num(o.seg_abs_mm)},
            {"seg_rel_pct", num(o.seg_rel_pct)},
            {"points", o.points},
            {"p2s_mean_mm", num(o.p2s_mean_mm)},
            {"p2s_median_mm", num(o.p2s_median_mm)},
            {"p2s_p95_mm", num(o.p2s_p95_mm)},
            {"p2s_max_mm", num(o.p2s_max_mm)},
            {"far_pct", num(o.far_pct)},
            {"coverage_pct", num(o.coverage_pct)},
            {"iou", num(o.iou)}};
  json t = json::object();
  for (const auto& [k, v] : o.stage_ms) t[k] = num(v);
  j["stage_ms"] = t;
  return j;
}

}  // namespace

std::string EvalReport::to_markdown() const {
  const std::vector<std::string> stages = stage_columns(*this);
  std::ostringstream os;
  os << "| Object | m (=w) | k | mean \\|L-L_gt\\| (mm) | Err (%) | p2s mean / median / p95 (mm) | >"
     << fmt(params.far_threshold_m * 1000, 0) << " mm (%) | coverage (%) | IoU |";
  for (const auto& s : stages) os << " T_" << s << " (ms) |";
  os << "\n|---|---:|---:|---:|---:|---:|---:|---:|---:|";
  for (std::size_t i = 0; i < stages.size(); ++i) os << "---:|";
  os << "\n";
  for (const auto& o : objects) os << md_row(o, stages) << "\n";
  if (!objects.empty()) {
    ObjectRow m = mean;
    m.name = "**Mean**";
    os << md_row(m, stages) << "\n";
  }
  os << "\nFrames evaluated: " << frames_evaluated << " (" << frames_without_recon
     << " scene frames without reconstruction); segments: " << mean.pairs << " (J = " << params.pairs
     << " per object and frame, seed " << params.seed << ", ends within " << fmt(params.contour_band_px, 1)
     << " px of the contour, L_gt >= " << fmt(params.min_gt_length_m * 1000, 0) << " mm); points: " << mean.points
     << "; unmatched predictions: " << unmatched_predictions << " (match at IoU >= " << fmt(params.match_iou, 2)
     << "); coverage radius " << fmt(params.coverage_radius_px, 1) << " px.\n";
  os << segmentation.to_markdown();
  return os.str();
}

std::string EvalReport::to_json() const {
  json j;
  j["scene"] = scene;
  j["recon"] = recon;
  j["params"] = {{"pairs", params.pairs},
                 {"seed", params.seed},
                 {"contour_band_px", params.contour_band_px},
                 {"min_gt_length_m", params.min_gt_length_m},
                 {"max_tries_per_pair", params.max_tries_per_pair},
                 {"match_iou", params.match_iou},
                 {"coverage_radius_px", params.coverage_radius_px},
                 {"far_threshold_m", params.far_threshold_m}};
  j["frames_evaluated"] = frames_evaluated;
  j["frames_without_recon"] = frames_without_recon;
  j["unmatched_predictions"] = unmatched_predictions;
  j["objects"] = json::array();
  for (const auto& o : objects) j["objects"].push_back(row_json(o));
  j["mean"] = row_json(mean);
  json t = json::object();
  for (const auto& [k, v] : stage_ms) t[k] = num(v);
  j["stage_ms"] = t;
  j["segmentation"] = segmentation_json(segmentation);
  j["histograms"] = {{"p2s_mm", hist_json(p2s_hist_mm)}, {"seg_rel_pct", hist_json(seg_rel_hist_pct)}};
  j["frames"] = json::array();
  for (const auto& f : per_frame) {
    j["frames"].push_back({{"frame", f.frame_id},
                           {"class_id", f.class_id},
                           {"pred_id", f.pred_id},
                           {"iou", num(f.iou)},
                           {"pairs", f.pairs},
                           {"seg_abs_mm", num(f.seg_abs_mm)},
                           {"seg_rel_pct", num(f.seg_rel_pct)},
                           {"points", f.points},
                           {"p2s_mean_mm", num(f.p2s_mean_mm)},
                           {"coverage_pct", num(f.coverage_pct)}});
  }
  return j.dump(2) + "\n";
}

}  // namespace objrecon::eval
