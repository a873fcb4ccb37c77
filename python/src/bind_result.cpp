#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "stages.hpp"

namespace objrecon::python {

void bind_reconstruction(py::module_& m) {
  py::class_<ObjectReconstruction>(m, "ObjectReconstruction", "One reconstructed instance.")
      .def_readonly("id", &ObjectReconstruction::id,
                    "1-based; = the points' instance and the instance image")
      .def_readonly("class_id", &ObjectReconstruction::class_id)
      .def_readonly("class_name", &ObjectReconstruction::class_name)
      .def_readonly("score", &ObjectReconstruction::score)
      .def_property_readonly("box",
                             [](const ObjectReconstruction& o) {
                               return py::make_tuple(o.box.u0, o.box.v0, o.box.u1, o.box.v1);
                             })
      .def_readonly("w", &ObjectReconstruction::w, "mask pixels")
      .def_readonly("k", &ObjectReconstruction::k, "selected pixels")
      .def_readonly("recovered", &ObjectReconstruction::recovered)
      .def_readonly("repaired", &ObjectReconstruction::repaired)
      .def_readonly("unresolved", &ObjectReconstruction::unresolved)
      .def_readonly("edge_dropped", &ObjectReconstruction::edge_dropped)
      .def_readonly("dc", &ObjectReconstruction::dc, "BCC-Drop d_c, metres")
      .def_readonly("radius", &ObjectReconstruction::radius, "BCC-Drop kept radius, metres")
      .def_property_readonly("points",
                             [](py::object self) {
                               return point_view(self.cast<ObjectReconstruction&>().points, self);
                             })
      .def_property_readonly("dropped",
                             [](py::object self) {
                               return point_view(self.cast<ObjectReconstruction&>().dropped, self);
                             })
      .def("__repr__", [](const ObjectReconstruction& o) {
        return "ObjectReconstruction(id=" + std::to_string(o.id) +
               ", class_id=" + std::to_string(o.class_id) + ", class_name='" + o.class_name +
               "', points=" + std::to_string(o.points.size()) + ")";
      });

  py::class_<Reconstruction>(
      m, "Reconstruction",
      "reconstruct()'s result. points / dropped are structured NumPy views (xyz float32[3] "
      "metres, rgb uint8[3], u, v, instance, class_id uint16) of buffers this object owns.")
      .def_property_readonly(
          "points",
          [](py::object self) { return point_view(self.cast<Reconstruction&>().points, self); })
      .def_property_readonly(
          "dropped",
          [](py::object self) { return point_view(self.cast<Reconstruction&>().dropped, self); })
      .def_property_readonly(
          "instances",
          [](py::object self) {
            return image_view(self.cast<Reconstruction&>().rec.instances, self, false);
          },
          "(H, W) uint16 final masks: instance id per pixel, 0 = none")
      .def_property_readonly(
          "objects",
          [](py::object self) {
            py::list out;
            for (auto& o : self.cast<Reconstruction&>().rec.objects)
              out.append(py::cast(&o, py::return_value_policy::reference_internal, self));
            return out;
          })
      .def(
          "point_class_names",
          [](const Reconstruction& r) {
            std::vector<std::string> by_id(r.rec.objects.size() + 1);
            for (const auto& o : r.rec.objects) by_id.at(o.id) = o.class_name;
            py::list names;
            for (const auto& p : r.points) names.append(by_id.at(p.instance));
            return py::module_::import("numpy").attr("array")(names, py::arg("dtype") = "str");
          },
          "The class name of each point (a NumPy str array, a copy).")
      .def_readonly("segment_ms", &Reconstruction::segment_ms)
      .def_property_readonly("vjtr_ms", [](const Reconstruction& r) { return r.rec.vjtr_ms; })
      .def_property_readonly("bcc_ms", [](const Reconstruction& r) { return r.rec.bcc_ms; })
      .def("__len__", [](const Reconstruction& r) { return r.points.size(); })
      .def("__repr__", [](const Reconstruction& r) {
        return "Reconstruction(objects=" + std::to_string(r.rec.objects.size()) +
               ", points=" + std::to_string(r.points.size()) +
               ", dropped=" + std::to_string(r.dropped.size()) + ")";
      });
}

}  // namespace objrecon::python
