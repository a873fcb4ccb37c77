// The extension module objrecon._objrecon; the package objrecon (python/objrecon) re-exports it.
#include <pybind11/pybind11.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "objrecon/io/frame_source.hpp"
#include "params.hpp"

PYBIND11_MODULE(_objrecon, m) {
  namespace py = pybind11;
  using namespace objrecon::python;
  m.doc() =
      "objrecon: labelled, metric 3D object points from RGB-D frames (C++ core, NumPy in and out)";
  py::register_exception<objrecon::io::IoError>(m, "IoError", PyExc_OSError);
  bind_params(m);
  bind_frame(m);
  bind_stages(m);
  bind_eval(m);
  m.def("point_dtype", &point_dtype, "The structured dtype of the point arrays.");
}
