#include "params.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/eval/metrics.hpp"
#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "objrecon/segment_dnn/yolact.hpp"

namespace objrecon::python {

namespace {

/// A parameter class: keyword constructor, validate(), to_dict(), repr, and `_fields` (the
/// names the keyword constructor accepts).
template <typename T>
class ParamsClass {
 public:
  ParamsClass(py::module_& m, const char* name, const std::string& header) : c_(m, name) {
    c_.doc() = std::string(name) +
               "(**fields): the C++ struct of the same name with its defaults; fields, units and "
               "defaults are documented in " +
               header + ". Bad values raise ValueError.";
    c_.def(py::init([](const py::kwargs& kw) { return params_arg<T>(py::none(), kw); }));
    c_.def(
        "validate", [](const T& t) { t.validate(); }, "Raises ValueError naming a bad field.");
    c_.def("to_dict", [](py::object self) {
      py::dict d;
      for (auto f : self.attr("_fields")) {
        py::object v = self.attr(f);
        d[f] = py::hasattr(v, "_fields") ? v.attr("to_dict")() : v;
      }
      return d;
    });
    c_.def("__repr__", [name = std::string(name)](py::object self) {
      std::string s = name + "(";
      bool first = true;
      for (auto f : self.attr("_fields")) {
        s += (first ? "" : ", ") + py::str(f).cast<std::string>() + "=" +
             py::repr(self.attr(f)).cast<std::string>();
        first = false;
      }
      return s + ")";
    });
  }
  ~ParamsClass() { c_.attr("_fields") = py::tuple(names_); }
  ParamsClass(const ParamsClass&) = delete;
  ParamsClass& operator=(const ParamsClass&) = delete;

  template <typename M>
  ParamsClass& field(const char* name, M T::*member) {
    c_.def_readwrite(name, member);
    names_.append(name);
    return *this;
  }
  /// An enum field exposed as its string; parse throws std::invalid_argument for a bad name.
  template <typename E, typename Parse>
  ParamsClass& enum_field(const char* name, E T::*member, Parse parse) {
    c_.def_property(
        name, [member](const T& t) { return to_string(t.*member); },
        [member, parse](T& t, const std::string& s) { t.*member = parse(s); });
    names_.append(name);
    return *this;
  }

 private:
  py::class_<T> c_;
  py::list names_;
};

}  // namespace

py::dict kwargs_arg(py::handle obj, const char* what) {
  if (obj.is_none()) return py::dict();
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error(std::string(what) + ": expected a dict or None");
  return py::reinterpret_borrow<py::dict>(obj).attr("copy")();
}

void apply_kwargs(py::object& target, const py::dict& kwargs) {
  const py::tuple fields = target.attr("_fields");
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    bool known = false;
    for (auto f : fields) known = known || py::str(f).cast<std::string>() == key;
    if (!known) {
      std::string list;
      for (auto f : fields) list += (list.empty() ? "" : ", ") + py::str(f).cast<std::string>();
      throw py::type_error(py::str(target.get_type().attr("__name__")).cast<std::string>() +
                           ": unknown parameter '" + key + "' (parameters: " + list + ")");
    }
    py::object value = py::reinterpret_borrow<py::object>(item.second);
    py::object current = target.attr(key.c_str());
    if (py::isinstance<py::dict>(value) && py::hasattr(current, "_fields")) {
      py::object nested = current.get_type()();
      apply_kwargs(nested, py::reinterpret_borrow<py::dict>(value));
      value = nested;
    }
    target.attr(key.c_str()) = value;
  }
}

void bind_params(py::module_& m) {
  {
    ParamsClass<VjtrParams> c(m, "VjtrParams", "src/core/include/objrecon/core/vjtr.hpp");
    c.enum_field("selection", &VjtrParams::selection, parse_point_selection)
        .field("stride", &VjtrParams::stride)
        .enum_field("depth", &VjtrParams::depth, parse_depth_mode)
        .field("recovery_radius", &VjtrParams::recovery_radius)
        .field("band_px", &VjtrParams::band_px)
        .field("support_radius", &VjtrParams::support_radius)
        .field("max_fill_radius", &VjtrParams::max_fill_radius)
        .field("jump_abs_m", &VjtrParams::jump_abs_m)
        .field("jump_coeff", &VjtrParams::jump_coeff)
        .field("min_part_fraction", &VjtrParams::min_part_fraction)
        .field("min_surface_px", &VjtrParams::min_surface_px)
        .field("min_support", &VjtrParams::min_support)
        .field("drop_within_px", &VjtrParams::drop_within_px)
        .field("drop_filled_within_px", &VjtrParams::drop_filled_within_px)
        .field("max_tilt_deg", &VjtrParams::max_tilt_deg)
        .field("grazing_rms_factor", &VjtrParams::grazing_rms_factor)
        .field("quadratic", &VjtrParams::quadratic)
        .field("tol_abs_m", &VjtrParams::tol_abs_m)
        .field("tol_sigma", &VjtrParams::tol_sigma)
        .field("noise_coeff", &VjtrParams::noise_coeff)
        .field("min_depth_m", &VjtrParams::min_depth_m)
        .field("max_depth_m", &VjtrParams::max_depth_m);
  }
  {
    ParamsClass<BccDropParams> c(m, "BccDropParams", "src/core/include/objrecon/core/bcc_drop.hpp");
    c.enum_field("mode", &BccDropParams::mode, parse_bcc_mode)
        .field("neighbor_fraction", &BccDropParams::neighbor_fraction)
        .field("lambda_", &BccDropParams::lambda)
        .field("gap_min_m", &BccDropParams::gap_min_m)
        .field("gap_dc_factor", &BccDropParams::gap_dc_factor)
        .field("keep_cluster_fraction", &BccDropParams::keep_cluster_fraction)
        .field("min_points", &BccDropParams::min_points);
  }
  {
    ParamsClass<ReconstructParams> c(m, "ReconstructParams",
                                     "src/core/include/objrecon/core/reconstruct.hpp");
    c.field("vjtr", &ReconstructParams::vjtr)
        .field("bcc", &ReconstructParams::bcc)
        .field("normalize", &ReconstructParams::normalize)
        .field("min_mask_pixels", &ReconstructParams::min_mask_pixels)
        .field("threads", &ReconstructParams::threads);
  }
  using segment::CloudParams, segment::PlaneParams, segment::GeometricParams,
      segment::GroundTruthParams;
  {
    ParamsClass<CloudParams> c(m, "CloudParams",
                               "src/segment/include/objrecon/segment/organized_cloud.hpp");
    c.field("step", &CloudParams::step)
        .field("depth_jump_at_1m", &CloudParams::depth_jump_at_1m)
        .field("normal_radius", &CloudParams::normal_radius);
  }
  {
    ParamsClass<PlaneParams> c(m, "PlaneParams", "src/segment/include/objrecon/segment/plane.hpp");
    c.field("max_iterations", &PlaneParams::max_iterations)
        .field("confidence", &PlaneParams::confidence)
        .field("eval_points", &PlaneParams::eval_points)
        .field("dist_tol_abs", &PlaneParams::dist_tol_abs)
        .field("dist_tol_quad", &PlaneParams::dist_tol_quad)
        .field("normal_tol_deg", &PlaneParams::normal_tol_deg)
        .field("min_inlier_fraction", &PlaneParams::min_inlier_fraction)
        .field("refine_iterations", &PlaneParams::refine_iterations)
        .field("seed", &PlaneParams::seed);
  }
  {
    ParamsClass<GeometricParams> c(m, "GeometricParams",
                                   "src/segment/include/objrecon/segment/geometric.hpp");
    c.field("cloud", &GeometricParams::cloud)
        .field("plane", &GeometricParams::plane)
        .field("table_tol_abs", &GeometricParams::table_tol_abs)
        .field("table_tol_quad", &GeometricParams::table_tol_quad)
        .field("table_window", &GeometricParams::table_window)
        .field("crease_deg", &GeometricParams::crease_deg)
        .field("crease_reach", &GeometricParams::crease_reach)
        .field("veil_deg", &GeometricParams::veil_deg)
        .field("colour_edge", &GeometricParams::colour_edge)
        .field("colour_intensity_weight", &GeometricParams::colour_intensity_weight)
        .field("colour_weight", &GeometricParams::colour_weight)
        .field("seed_level", &GeometricParams::seed_level)
        .field("merge_level", &GeometricParams::merge_level)
        .field("min_seed_cells", &GeometricParams::min_seed_cells)
        .field("cavity_max_plane_contact", &GeometricParams::cavity_max_plane_contact)
        .field("cavity_rim_tol", &GeometricParams::cavity_rim_tol)
        .field("cavity_min_rim_ratio", &GeometricParams::cavity_min_rim_ratio)
        .field("invalid_reach", &GeometricParams::invalid_reach)
        .field("max_base_height", &GeometricParams::max_base_height)
        .field("max_height", &GeometricParams::max_height)
        .field("min_inside_fraction", &GeometricParams::min_inside_fraction)
        .field("hull_margin", &GeometricParams::hull_margin)
        .field("min_pixels", &GeometricParams::min_pixels)
        .field("threads", &GeometricParams::threads);
  }
  {
    ParamsClass<GroundTruthParams> c(m, "GroundTruthParams",
                                     "src/segment/include/objrecon/segment/ground_truth.hpp");
    c.field("class_names", &GroundTruthParams::class_names)
        .field("min_pixels", &GroundTruthParams::min_pixels);
  }
  {
    using segment_dnn::YolactParams;
    ParamsClass<YolactParams> c(m, "YolactParams",
                                "src/segment_dnn/include/objrecon/segment_dnn/yolact.hpp");
    c.field("model", &YolactParams::model)
        .field("score_threshold", &YolactParams::score_threshold)
        .field("threads", &YolactParams::threads)
        .field("expected_classes", &YolactParams::expected_classes);
  }
  {
    using eval::EvalParams;
    ParamsClass<EvalParams> c(m, "EvalParams", "src/eval/include/objrecon/eval/metrics.hpp");
    c.field("pairs", &EvalParams::pairs)
        .field("seed", &EvalParams::seed)
        .field("contour_band_px", &EvalParams::contour_band_px)
        .field("min_gt_length_m", &EvalParams::min_gt_length_m)
        .field("max_tries_per_pair", &EvalParams::max_tries_per_pair)
        .field("match_iou", &EvalParams::match_iou)
        .field("coverage_radius_px", &EvalParams::coverage_radius_px)
        .field("far_threshold_m", &EvalParams::far_threshold_m)
        .field("threads", &EvalParams::threads);
  }
}

}  // namespace objrecon::python
