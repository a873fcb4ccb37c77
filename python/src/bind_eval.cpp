// Whole recordings and evaluation: run (the pipeline behind `objrecon run`, writing the same
// files), evaluate (behind `objrecon eval`) and match_instances (mask IoU matching of one frame).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>

#include "arrays.hpp"
#include "bindings.hpp"
#include "objrecon/eval/evaluate.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "params.hpp"

namespace objrecon::python {

namespace {

py::dict stats_dict(const pipeline::StageStats& s) {
  py::dict d;
  d["mean"] = s.mean;
  d["median"] = s.median;
  return d;
}

void bind_run(py::module_& m) {
  py::class_<pipeline::RunSummary>(m, "RunSummary", "What run() measured (as summary.json).")
      .def_readonly("frames", &pipeline::RunSummary::frames)
      .def_readonly("wall_s", &pipeline::RunSummary::wall_s)
      .def_readonly("fps_compute", &pipeline::RunSummary::fps_compute)
      .def_readonly("fps_end_to_end", &pipeline::RunSummary::fps_end_to_end)
      .def_readonly("points", &pipeline::RunSummary::points)
      .def_readonly("dropped", &pipeline::RunSummary::dropped)
      .def_property_readonly("stage_ms", [](const pipeline::RunSummary& s) {
        py::dict d;
        d["read"] = stats_dict(s.read), d["segment"] = stats_dict(s.segment),
        d["vjtr"] = stats_dict(s.vjtr);
        d["bcc_drop"] = stats_dict(s.bcc_drop), d["write"] = stats_dict(s.write),
        d["compute"] = stats_dict(s.compute);
        return d;
      });

  m.def(
      "run",
      [](io::FrameSource& source, const std::filesystem::path& out, py::handle segmenter,
         py::handle segmenter_params, std::size_t max_frames, const std::string& export_format,
         int io_nice, py::handle params, const py::kwargs& kw) {
        pipeline::RunOptions o;
        o.recon = params_arg<ReconstructParams>(params, kw);
        const py::dict sp = kwargs_arg(segmenter_params, "segmenter_params");
        const SegmenterPtr seg = segmenter_arg(segmenter, sp, o.recon.threads, &source);
        o.out_dir = out;
        o.segmenter_name = seg->name();
        o.max_frames = max_frames;
        o.export_format = pipeline::parse_export_format(export_format);
        o.io_nice = io_nice;
        o.validate();
        source.seek(0);
        py::gil_scoped_release unlocked;
        return pipeline::run(source, *seg, o);
      },
      py::arg("source"), py::arg("out"), py::kw_only(), py::arg("segmenter") = "geometric",
      py::arg("segmenter_params") = py::none(), py::arg("max_frames") = 0,
      py::arg("export") = "none", py::arg("io_nice") = pipeline::RunOptions{}.io_nice,
      py::arg("params") = py::none(),
      "Runs the pipeline of `objrecon run` over a FrameSource from its first frame and writes the "
      "same files into "
      "`out` (FID.ply, FID-instances.png, FID.json, summary.json). Keywords are ReconstructParams "
      "fields.");
}

void bind_evaluate(py::module_& m) {
  using eval::ObjectRow;
  py::class_<ObjectRow>(
      m, "ObjectRow",
      "One GT object over the evaluated frames (a row of Table 4); NaN = undefined.")
      .def_readonly("class_id", &ObjectRow::class_id)
      .def_readonly("name", &ObjectRow::name)
      .def_readonly("frames", &ObjectRow::frames)
      .def_readonly("matched", &ObjectRow::matched)
      .def_readonly("w", &ObjectRow::w)
      .def_readonly("k", &ObjectRow::k)
      .def_readonly("pairs", &ObjectRow::pairs)
      .def_readonly("seg_abs_mm", &ObjectRow::seg_abs_mm, "Eq. (15) |L_rec - L_gt|, mm")
      .def_readonly("seg_rel_pct", &ObjectRow::seg_rel_pct, "Eq. (15) e_j, %")
      .def_readonly("points", &ObjectRow::points)
      .def_readonly("p2s_mean_mm", &ObjectRow::p2s_mean_mm)
      .def_readonly("p2s_median_mm", &ObjectRow::p2s_median_mm)
      .def_readonly("p2s_p95_mm", &ObjectRow::p2s_p95_mm)
      .def_readonly("far_pct", &ObjectRow::far_pct)
      .def_readonly("coverage_pct", &ObjectRow::coverage_pct)
      .def_readonly("iou", &ObjectRow::iou)
      .def_readonly("stage_ms", &ObjectRow::stage_ms);

  using eval::SegmentationReport;
  py::class_<SegmentationReport>(m, "SegmentationReport",
                                 "Instance-segmentation metrics (eval/segmentation.hpp).")
      .def_property_readonly("mean_iou_all",
                             [](const SegmentationReport& r) { return r.totals.mean_iou_all(); })
      .def_property_readonly(
          "mean_iou_matched",
          [](const SegmentationReport& r) { return r.totals.mean_iou_matched(); })
      .def_property_readonly("class_accuracy",
                             [](const SegmentationReport& r) { return r.totals.class_accuracy(); })
      .def_property_readonly("precision",
                             [](const SegmentationReport& r) { return r.totals.precision(); })
      .def_property_readonly("recall",
                             [](const SegmentationReport& r) { return r.totals.recall(); })
      .def_property_readonly("mask_ap", [](const SegmentationReport& r) { return r.ap.ap; })
      .def_property_readonly("mask_ap_agnostic",
                             [](const SegmentationReport& r) { return r.ap_agnostic.ap; })
      .def_readonly("class_agnostic", &SegmentationReport::class_agnostic)
      .def("to_markdown", &SegmentationReport::to_markdown);

  using eval::EvalReport;
  py::class_<EvalReport>(m, "EvalReport",
                         "The evaluation of a reconstruction folder (as eval.md / eval.json).")
      .def_readonly("scene", &EvalReport::scene)
      .def_readonly("recon", &EvalReport::recon)
      .def_readonly("frames_evaluated", &EvalReport::frames_evaluated)
      .def_readonly("frames_without_recon", &EvalReport::frames_without_recon)
      .def_readonly("unmatched_predictions", &EvalReport::unmatched_predictions)
      .def_readonly("objects", &EvalReport::objects)
      .def_readonly("mean", &EvalReport::mean)
      .def_readonly("stage_ms", &EvalReport::stage_ms)
      .def_readonly("segmentation", &EvalReport::segmentation)
      .def("to_markdown", &EvalReport::to_markdown)
      .def("to_json", &EvalReport::to_json);

  m.def(
      "evaluate",
      [](const std::filesystem::path& scene, const std::filesystem::path& recon,
         const std::string& format, py::handle params, const py::kwargs& kw) {
        const eval::EvalParams p = params_arg<eval::EvalParams>(params, kw);
        io::SourceOptions so;
        so.path = scene;
        so.format = io::parse_format(format);
        py::gil_scoped_release unlocked;
        return eval::evaluate(so, recon, p);
      },
      py::arg("scene"), py::arg("recon"), py::kw_only(), py::arg("format") = "auto",
      py::arg("params") = py::none(),
      "Evaluates the output folder of run() / `objrecon run` against a scene with ground truth "
      "(label.png, poses, "
      "meshes): Eq. (15)-(16) segment-length error, point-to-surface distance, coverage, mask IoU "
      "and the "
      "segmentation metrics, as `objrecon eval`. Keywords are EvalParams fields.");

  m.def(
      "match_instances",
      [](py::handle predicted, py::handle gt_label, py::handle gt_classes, double min_iou) {
        const LabelImage pred = label_from(predicted, "predicted");
        const LabelImage gt = label_from(gt_label, "gt_label");
        std::vector<std::uint16_t> classes;
        if (gt_classes.is_none()) {
          std::vector<bool> seen(65536, false);
          for (const auto c : gt.data) seen[c] = true;
          for (std::size_t c = 1; c < seen.size(); ++c)
            if (seen[c]) classes.push_back(static_cast<std::uint16_t>(c));
        } else {
          classes = gt_classes.cast<std::vector<std::uint16_t>>();
        }
        const eval::Matching r = eval::match_instances(pred, gt, classes, min_iou);
        py::list objects;
        for (const auto& o : r.objects)
          objects.append(py::make_tuple(o.class_id, o.pred_id, o.iou));
        return py::make_tuple(objects, r.unmatched_predictions);
      },
      py::arg("predicted"), py::arg("gt_label"), py::arg("gt_classes") = py::none(),
      py::arg("min_iou") = eval::EvalParams{}.match_iou,
      "Greedy one-to-one matching by mask IoU of an instance image (e.g. Reconstruction.instances) "
      "with the GT "
      "objects of a label image (default: every non-zero label). Returns ([(class_id, pred_id, "
      "iou)], "
      "unmatched_predictions); pred_id 0 = missed.");
}

}  // namespace

void bind_eval(py::module_& m) {
  bind_run(m);
  bind_evaluate(m);
}

}  // namespace objrecon::python
