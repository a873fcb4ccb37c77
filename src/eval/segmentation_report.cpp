// SegmentationReport as Markdown and JSON.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "objrecon/eval/segmentation.hpp"
#include "number_format.hpp"
#include "segmentation_json.hpp"

namespace objrecon::eval {

namespace {

using nlohmann::json;

using detail::fmt;
using detail::num;

/// "AP50" for IoU 0.5, "AP75" for 0.75, "AP@0.625" otherwise.
std::string ap_label(double iou) {
  const double pct = 100 * iou;
  if (std::abs(pct - std::round(pct)) < 1e-9) return "AP" + fmt(pct, 0);
  return "AP@" + fmt(iou, 3);
}

json counts_json(const SegmentationCounts& c) {
  return {{"gt_objects", c.gt_objects},
          {"predictions", c.predictions},
          {"matched", c.matched},
          {"class_correct", c.class_correct},
          {"mean_iou_matched", num(c.mean_iou_matched())},
          {"mean_iou_all", num(c.mean_iou_all())},
          {"class_accuracy", num(c.class_accuracy())},
          {"precision", num(c.precision())},
          {"recall", num(c.recall())}};
}

json ap_json(const ApResult& a) {
  json classes = json::array();
  for (const ClassAp& c : a.classes) {
    classes.push_back({{"class_id", c.class_id},
                       {"name", c.name},
                       {"gt_objects", c.gt_objects},
                       {"detections", c.detections},
                       {"true_positives", c.true_positives},
                       {"ap", num(c.ap)}});
  }
  return {{"ap", num(a.ap)}, {"classes", classes}};
}

}  // namespace

json segmentation_json(const SegmentationReport& r) {
  json j = counts_json(r.totals);
  j["params"] = {{"match_iou", r.params.match_iou}, {"ap_iou", r.params.ap_iou},
                 {"recall_points", r.params.recall_points}};
  j["frames_evaluated"] = r.frames.size();
  j["class_agnostic"] = r.class_agnostic;
  j["mask_ap"] = num(r.ap.ap);
  j["mask_ap_agnostic"] = num(r.ap_agnostic.ap);
  j["ap_classes"] = ap_json(r.ap)["classes"];
  j["frames"] = json::array();
  for (const FrameSegmentation& f : r.frames) {
    json fj = counts_json(f.counts);
    fj["frame"] = f.frame_id;
    fj["objects"] = json::array();
    for (const GtMatch& m : f.objects) {
      fj["objects"].push_back(
          {{"class_id", m.gt_class}, {"pred_id", m.pred_id}, {"pred_class_id", m.pred_class}, {"iou", m.iou}});
    }
    j["frames"].push_back(fj);
  }
  return j;
}

std::string SegmentationReport::to_markdown() const {
  if (frames.empty()) return "";
  const SegmentationCounts& t = totals;
  const std::string ap_name = "mask " + ap_label(params.ap_iou);
  std::ostringstream os;
  os << "\n## Segmentation\n\n"
     << "Masks of FID-instances.png (the segmenter's, overlaps given to the higher score) against label.png, "
     << frames.size() << " frames: " << t.gt_objects
     << " GT objects, " << t.predictions << " predicted instances, " << t.matched
     << " matched (class-agnostic, one-to-one, greedy by mask IoU, IoU >= " << fmt(params.match_iou, 2) << ").\n\n"
     << "| mean IoU (matched) | mean IoU (all GT, missed = 0) | class accuracy (%) | precision (%) | recall (%) | "
     << ap_name << " | " << ap_name << ", class-agnostic |\n"
     << "|---:|---:|---:|---:|---:|---:|---:|\n"
     << "| " << fmt(t.mean_iou_matched(), 3) << " | " << fmt(t.mean_iou_all(), 3) << " | "
     << fmt(100 * t.class_accuracy(), 1) << " | " << fmt(100 * t.precision(), 1) << " | "
     << fmt(100 * t.recall(), 1) << " | " << fmt(ap.ap, 3) << " | " << fmt(ap_agnostic.ap, 3) << " |\n\n";
  if (class_agnostic) {
    os << "Class-agnostic segmenter (no predicted class id): class accuracy and the class-aware AP are 0 by "
          "construction (no AP per class shown); the class-agnostic AP lets every prediction match any GT "
          "object.\n\n";
  } else {
    os << "| Class | GT objects | detections | TP | " << ap_name << " |\n|---|---:|---:|---:|---:|\n";
    for (const ClassAp& c : ap.classes) {
      os << "| " << (c.name.empty() ? std::to_string(c.class_id) : c.name) << " | " << c.gt_objects << " | "
         << c.detections << " | " << c.true_positives << " | " << fmt(c.ap, 3) << " |\n";
    }
    os << "\n";
  }
  os << "AP: COCO-style over all frames, a prediction is a true positive when it takes an unmatched GT object "
        "of its own class at mask IoU >= "
     << fmt(params.ap_iou, 2) << " (in decreasing score), " << params.recall_points
     << "-point interpolated precision, averaged over the " << ap.classes.size()
     << " classes of the ground truth. Precision = matched / predicted instances; recall = matched / GT "
        "objects; class accuracy = matched with the right class id / matched. Per-frame detail in eval.json.\n";
  return os.str();
}

}  // namespace objrecon::eval
