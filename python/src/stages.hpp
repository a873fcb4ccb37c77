// What reconstruct() returns to Python: the C++ result and its points flattened once, which the
// NumPy arrays of the Python object view in place.
#pragma once

#include <pybind11/pybind11.h>

#include <vector>

#include "objrecon/core/reconstruct.hpp"

namespace objrecon::python {

namespace py = pybind11;

struct Reconstruction {
  FrameReconstruction rec;
  std::vector<ObjectPoint> points;   ///< Every object's final points in object order (as FID.ply).
  std::vector<ObjectPoint> dropped;  ///< Every object's BCC-Drop P_out, in the same order.
  double segment_ms = 0;             ///< Segmenter wall time (0 when masks were given).
};

void bind_reconstruction(py::module_& m);  ///< ObjectReconstruction and Reconstruction.

}  // namespace objrecon::python
