// The stages: instances and segmenters, VJTR, BCC-Drop, and reconstruct (segment -> VJTR ->
// BCC-Drop in one call). Results own their buffers; NumPy arrays returned from them are views.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <memory>
#include <opencv2/core/utils/logger.hpp>

#include "arrays.hpp"
#include "bindings.hpp"
#include "objrecon/core/reconstruct.hpp"
#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "objrecon/segment_dnn/yolact.hpp"
#include "params.hpp"
#include "stages.hpp"

namespace objrecon::python {

namespace {

using segment::InstanceSegmenter;

py::tuple box_tuple(const BBox& b) { return py::make_tuple(b.u0, b.v0, b.u1, b.v1); }

std::shared_ptr<segment_dnn::YolactSegmenter> make_yolact(const segment_dnn::YolactParams& p) {
  // OpenCV's ONNX importer warns about objrecon's custom layer domain while reading the model;
  // silence it for the constructor only (the level is process-wide and shared with cv2).
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  try {
    py::gil_scoped_release unlocked;
    auto s = std::make_shared<segment_dnn::YolactSegmenter>(p);
    cv::utils::logging::setLogLevel(level);
    return s;
  } catch (...) {
    cv::utils::logging::setLogLevel(level);
    throw;
  }
}

/// A segmenter object, or one made by name with `kwargs` as its parameters. Geometric takes the
/// caller's thread count unless kwargs set one (as the CLI does).
}  // namespace

SegmenterPtr segmenter_arg(py::handle segmenter, const py::dict& kwargs, int threads,
                           const io::FrameSource* source) {
  if (!py::isinstance<py::str>(segmenter)) {
    if (py::len(kwargs) != 0)
      throw py::type_error(
          "segmenter parameters go to a segmenter made by name, not to a segmenter object");
    return segmenter.cast<SegmenterPtr>();
  }
  const auto name = segmenter.cast<std::string>();
  if (name == "geometric") {
    py::dict kw = kwargs.attr("copy")();
    if (!kw.contains("threads")) kw["threads"] = threads;
    return std::make_shared<segment::GeometricSegmenter>(
        params_arg<segment::GeometricParams>(py::none(), kw));
  }
  // With a source, as the CLI: ground truth is named by the source's classes, and a yolact model
  // must know as many classes as the source.
  const auto names = source ? source->class_names() : std::vector<std::string>{};
  if (name == "ground-truth" || name == "ground_truth") {
    py::dict kw = kwargs.attr("copy")();
    if (!kw.contains("class_names") && !names.empty()) kw["class_names"] = names;
    return std::make_shared<segment::GroundTruthSegmenter>(
        params_arg<segment::GroundTruthParams>(py::none(), kw));
  }
  if (name == "yolact") {
    if (!kwargs.contains("model"))
      throw py::value_error("segmenter 'yolact' needs model=PATH (a .yolact file)");
    py::dict kw = kwargs.attr("copy")();
    if (!kw.contains("expected_classes") && names.size() > 1)
      kw["expected_classes"] = static_cast<int>(names.size()) - 1;
    return make_yolact(params_arg<segment_dnn::YolactParams>(py::none(), kw));
  }
  throw py::value_error("unknown segmenter '" + name +
                        "' (expected geometric, ground-truth or yolact)");
}

namespace {

std::vector<Instance> run_segmenter(const InstanceSegmenter& s, const Frame& f,
                                    double* ms = nullptr) {
  py::gil_scoped_release unlocked;
  const auto t0 = std::chrono::steady_clock::now();
  auto out = s.segment(f);
  if (ms)
    *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

Instance instance_from(py::handle obj, std::size_t i) {
  if (py::isinstance<Instance>(obj)) return obj.cast<Instance>();
  Instance inst;
  inst.mask = mask_from(obj, ("masks[" + std::to_string(i) + "]").c_str());
  return inst;
}

template <typename T>
T item_or(py::handle seq, std::size_t i, T fallback, const char* what, std::size_t n) {
  if (seq.is_none()) return fallback;
  if (py::len(seq) != n)
    throw py::value_error(std::string(what) + ": " + std::to_string(py::len(seq)) +
                          " entries for " + std::to_string(n) + " masks");
  return seq[py::int_(i)].cast<T>();
}

/// masks: a list of Instance objects or (H, W) masks, or an (N, H, W) / (H, W) array.
std::vector<Instance> instances_from(py::handle masks, const Frame& f, py::handle class_ids,
                                     py::handle class_names, py::handle scores) {
  py::list items;
  if (py::isinstance<py::list>(masks) || py::isinstance<py::tuple>(masks)) {
    items = py::list(py::reinterpret_borrow<py::object>(masks));
  } else {
    py::array a = py::module_::import("numpy").attr("asarray")(masks);
    if (a.ndim() == 2) {
      items.append(a);
    } else if (a.ndim() == 3) {
      for (py::ssize_t i = 0; i < a.shape(0); ++i) items.append(a[py::int_(i)]);
    } else {
      throw py::value_error("masks: expected a list of masks or an (N, H, W) array, got " +
                            std::to_string(a.ndim()) + " dimensions");
    }
  }
  const std::size_t n = py::len(items);
  std::vector<Instance> out;
  for (std::size_t i = 0; i < n; ++i) {
    Instance inst = instance_from(items[i], i);
    if (!inst.mask.same_size(f.depth))
      throw py::value_error("masks[" + std::to_string(i) + "] is " +
                            size_text(inst.mask.width, inst.mask.height) + " but the frame is " +
                            size_text(f.depth.width, f.depth.height));
    if (!py::isinstance<Instance>(items[i])) {
      inst.class_id = item_or<int>(class_ids, i, 0, "class_ids", n);
      inst.class_name = item_or<std::string>(class_names, i, "", "class_names", n);
      inst.score = item_or<float>(scores, i, 1.0f, "scores", n);
    }
    out.push_back(std::move(inst));
  }
  return out;
}

std::vector<ObjectPoint> flatten(const FrameReconstruction& rec, bool dropped) {
  std::vector<ObjectPoint> out;
  for (const auto& o : rec.objects) {
    const auto& v = dropped ? o.dropped : o.points;
    out.insert(out.end(), v.begin(), v.end());
  }
  return out;
}

void bind_instance_and_segmenters(py::module_& m) {
  py::class_<Instance>(m, "Instance", "One instance: a full-resolution mask (view) and its label.")
      .def(py::init([](py::handle mask, int class_id, std::string class_name, float score) {
             Instance i;
             i.mask = mask_from(mask, "mask");
             i.class_id = class_id;
             i.class_name = std::move(class_name);
             i.score = score;
             i.box = mask_bbox(i.mask);
             return i;
           }),
           py::arg("mask"), py::arg("class_id") = 0, py::arg("class_name") = "",
           py::arg("score") = 1.0f)
      .def_property_readonly(
          "mask",
          [](py::object self) { return image_view(self.cast<Instance&>().mask, self, false); })
      .def_readwrite("class_id", &Instance::class_id)
      .def_readwrite("class_name", &Instance::class_name)
      .def_readwrite("score", &Instance::score)
      .def_property_readonly(
          "box", [](const Instance& i) { return box_tuple(i.box); }, "(u0, v0, u1, v1), exclusive")
      .def("__repr__", [](const Instance& i) {
        return "Instance(class_id=" + std::to_string(i.class_id) + ", class_name='" + i.class_name +
               "', score=" + std::to_string(i.score) +
               ", pixels=" + std::to_string(mask_area(i.mask)) + ")";
      });

  py::class_<InstanceSegmenter, std::shared_ptr<InstanceSegmenter>>(
      m, "Segmenter", "A frame in, instances in decreasing score out.")
      .def(
          "segment",
          [](const InstanceSegmenter& s, py::handle frame, py::handle depth, py::handle K,
             double depth_scale) {
            std::optional<Frame> storage;
            return run_segmenter(s, frame_arg(frame, depth, K, depth_scale, storage));
          },
          py::arg("frame"), py::arg("depth") = py::none(), py::arg("K") = py::none(),
          py::arg("depth_scale") = 1000.0)
      .def_property_readonly("name", &InstanceSegmenter::name);

  using segment::GeometricParams, segment::GroundTruthParams, segment_dnn::YolactParams;
  py::class_<segment::GeometricSegmenter, InstanceSegmenter,
             std::shared_ptr<segment::GeometricSegmenter>>(
      m, "GeometricSegmenter", "Model-free segmenter of objects on a support plane (the default).")
      .def(py::init([](py::handle params, const py::kwargs& kw) {
             return std::make_shared<segment::GeometricSegmenter>(
                 params_arg<GeometricParams>(params, kw));
           }),
           py::arg("params") = py::none())
      .def_property_readonly("params", &segment::GeometricSegmenter::params);
  py::class_<segment::GroundTruthSegmenter, InstanceSegmenter,
             std::shared_ptr<segment::GroundTruthSegmenter>>(
      m, "GroundTruthSegmenter", "One instance per class id of the frame's gt_label.")
      .def(py::init([](py::handle params, const py::kwargs& kw) {
             return std::make_shared<segment::GroundTruthSegmenter>(
                 params_arg<GroundTruthParams>(params, kw));
           }),
           py::arg("params") = py::none())
      .def_property_readonly("params", &segment::GroundTruthSegmenter::params);
  py::class_<segment_dnn::YolactSegmenter, InstanceSegmenter,
             std::shared_ptr<segment_dnn::YolactSegmenter>>(
      m, "YolactSegmenter", "YOLACT++ on OpenCV DNN from a .yolact model file (docs/yolact.md).")
      .def(py::init([](py::handle params, const py::kwargs& kw) {
             return make_yolact(params_arg<YolactParams>(params, kw));
           }),
           py::arg("params") = py::none())
      .def_property_readonly("params", &segment_dnn::YolactSegmenter::params)
      .def_property_readonly("class_names", [](const segment_dnn::YolactSegmenter& s) {
        return s.metadata().class_names;
      });

  m.def(
      "segment",
      [](py::handle frame, py::handle depth, py::handle K, py::handle segmenter, double depth_scale,
         const py::kwargs& kw) {
        std::optional<Frame> storage;
        const Frame& f = frame_arg(frame, depth, K, depth_scale, storage);
        const SegmenterPtr s = segmenter_arg(segmenter, kw, 1, nullptr);
        return run_segmenter(*s, f);
      },
      py::arg("frame"), py::arg("depth") = py::none(), py::arg("K") = py::none(), py::kw_only(),
      py::arg("segmenter") = "geometric", py::arg("depth_scale") = 1000.0,
      "Instances of a frame (a Frame, or color, depth, K). segmenter: 'geometric', 'ground-truth' "
      "(needs the "
      "frame's gt_label), 'yolact' (needs model=PATH) or a Segmenter; further keywords are the "
      "parameters of "
      "the segmenter made by name (GeometricParams, GroundTruthParams, YolactParams).");
}

}  // namespace

void bind_stages(py::module_& m) {
  bind_instance_and_segmenters(m);

  py::class_<VjtrResult>(m, "VjtrResult",
                         "VJTR of one instance: depth fusion output W and its counts.")
      .def_property_readonly(
          "points",
          [](py::object self) { return point_view(self.cast<VjtrResult&>().points, self); })
      .def_property_readonly(
          "source",
          [](py::object self) {
            const auto& s = self.cast<VjtrResult&>().source;
            static_assert(sizeof(DepthSource) == 1);
            py::array a(py::dtype::of<std::uint8_t>(), {static_cast<py::ssize_t>(s.size())}, {1},
                        reinterpret_cast<const std::uint8_t*>(s.data()), self);
            a.attr("setflags")(py::arg("write") = false);
            return a;
          },
          "Per point: 0 raw depth, 1 recovered, 2 repaired.")
      .def_readonly("w", &VjtrResult::w)
      .def_readonly("k", &VjtrResult::k)
      .def_readonly("recovered", &VjtrResult::recovered)
      .def_readonly("repaired", &VjtrResult::repaired)
      .def_readonly("unresolved", &VjtrResult::unresolved)
      .def_readonly("edge_dropped", &VjtrResult::edge_dropped);

  m.def(
      "vjtr",
      [](const Frame& f, py::handle instance, int instance_id, py::handle params,
         const py::kwargs& kw) {
        if (instance_id < 1 || instance_id > 65535)
          throw py::value_error("instance_id must lie in 1..65535");
        const VjtrParams p = params_arg<VjtrParams>(params, kw);
        const Instance inst = instance_from(instance, 0);
        if (!inst.mask.same_size(f.depth))
          throw py::value_error("instance mask is " + size_text(inst.mask.width, inst.mask.height) +
                                " but the frame is " + size_text(f.depth.width, f.depth.height));
        py::gil_scoped_release unlocked;
        return vjtr(f, inst, static_cast<std::uint16_t>(instance_id), p);
      },
      py::arg("frame"), py::arg("instance"), py::arg("instance_id") = 1,
      py::arg("params") = py::none(),
      "VJTR (Eq. 1-9) on one instance (an Instance or a mask) of a Frame; keywords are VjtrParams "
      "fields.");

  py::class_<BccDropResult>(m, "BccDropResult", "BCC-Drop of one object's points.")
      .def_property_readonly(
          "keep",
          [](py::object self) {
            const auto& k = self.cast<BccDropResult&>().keep;
            py::array a(py::dtype("bool"), {static_cast<py::ssize_t>(k.size())}, {1}, k.data(),
                        self);
            a.attr("setflags")(py::arg("write") = false);
            return a;
          },
          "Per input point: True = in P_in.")
      .def_readonly("kept", &BccDropResult::kept)
      .def_readonly("dc", &BccDropResult::dc)
      .def_readonly("radius", &BccDropResult::radius)
      .def_readonly("centroid", &BccDropResult::centroid);

  m.def(
      "bcc_drop",
      [](py::handle points, py::handle params, const py::kwargs& kw) {
        const BccDropParams p = params_arg<BccDropParams>(params, kw);
        const auto xyz = xyz_from(points, "points");
        py::gil_scoped_release unlocked;
        return bcc_drop(xyz, p);
      },
      py::arg("points"), py::arg("params") = py::none(),
      "BCC-Drop (Eq. 10-14, Algorithm 1) on one object's points ((N, 3) or a point array); "
      "keywords are "
      "BccDropParams fields.");

  bind_reconstruction(m);

  m.def(
      "reconstruct",
      [](py::handle color, py::handle depth, py::handle K, py::handle masks, py::handle segmenter,
         py::handle segmenter_params, py::handle class_ids, py::handle class_names,
         py::handle scores, double depth_scale, py::handle params, const py::kwargs& kw) {
        const ReconstructParams p = params_arg<ReconstructParams>(params, kw);
        std::optional<Frame> storage;
        const Frame& f = frame_arg(color, depth, K, depth_scale, storage);
        Reconstruction out;
        std::vector<Instance> inst;
        if (masks.is_none()) {
          const py::dict sp = kwargs_arg(segmenter_params, "segmenter_params");
          inst =
              run_segmenter(*segmenter_arg(segmenter, sp, p.threads, nullptr), f, &out.segment_ms);
        } else {
          inst = instances_from(masks, f, class_ids, class_names, scores);
        }
        {
          py::gil_scoped_release unlocked;
          out.rec = reconstruct(f, inst, p);
          out.points = flatten(out.rec, false);
          out.dropped = flatten(out.rec, true);
        }
        return out;
      },
      py::arg("color"), py::arg("depth") = py::none(), py::arg("K") = py::none(),
      py::arg("masks") = py::none(), py::kw_only(), py::arg("segmenter") = "geometric",
      py::arg("segmenter_params") = py::none(), py::arg("class_ids") = py::none(),
      py::arg("class_names") = py::none(), py::arg("scores") = py::none(),
      py::arg("depth_scale") = 1000.0, py::arg("params") = py::none(),
      "segment -> VJTR -> BCC-Drop on one frame (a Frame, or color (H, W, 3) uint8, depth (H, W) "
      "float32 metres or "
      "uint16 / depth_scale, K). masks: Instances or (H, W) masks (earlier ones own overlapping "
      "pixels), with "
      "optional class_ids, class_names, scores; without masks the segmenter runs (name or object, "
      "segmenter_params for one made by name). Keywords are ReconstructParams fields (vjtr, bcc, "
      "normalize, "
      "min_mask_pixels, threads).");
}

}  // namespace objrecon::python
