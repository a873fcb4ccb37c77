// Intrinsics, Frame and the frame sources (YCB-Video scene, TUM sequence, plain folder).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::python {

namespace {

Frame make_frame(py::handle color, py::handle depth, py::handle K, double depth_scale,
                 py::handle gt_label, const std::string& id, std::size_t index) {
  Frame f;
  f.color = color_from(color, "color");
  f.depth = depth_from(depth, depth_scale, "depth");
  if (!f.color.same_size(f.depth))
    throw py::value_error("color is " + size_text(f.color.width, f.color.height) +
                          " but depth is " + size_text(f.depth.width, f.depth.height) +
                          "; they must be registered, of one size");
  f.intrinsics = intrinsics_from(K);
  if (!gt_label.is_none()) {
    f.gt_label = label_from(gt_label, "gt_label");
    if (!f.gt_label->same_size(f.depth))
      throw py::value_error("gt_label is " + size_text(f.gt_label->width, f.gt_label->height) +
                            " but the frame is " + size_text(f.depth.width, f.depth.height));
  }
  f.id = id;
  f.index = index;
  return f;
}

std::optional<Frame> next_frame(io::FrameSource& s) {
  py::gil_scoped_release unlocked;
  return s.next();
}

}  // namespace

const Frame& frame_arg(py::handle color_or_frame, py::handle depth, py::handle K,
                       double depth_scale, std::optional<Frame>& storage) {
  if (py::isinstance<Frame>(color_or_frame)) {
    if (!depth.is_none() || !K.is_none())
      throw py::type_error(
          "pass either a Frame, or color, depth and K; not a Frame and depth or K");
    return color_or_frame.cast<const Frame&>();
  }
  if (depth.is_none() || K.is_none())
    throw py::type_error("color needs depth and K (or pass a Frame)");
  storage = make_frame(color_or_frame, depth, K, depth_scale, py::none(), "", 0);
  return *storage;
}

void bind_frame(py::module_& m) {
  py::class_<Intrinsics>(m, "Intrinsics",
                         "Pinhole intrinsics with skew, Eq. (1): K = [[fx, skew, cx], [0, fy, cy], "
                         "[0, 0, 1]], pixels.")
      .def(py::init([](double fx, double fy, double cx, double cy, double skew) {
             Intrinsics K{fx, fy, cx, cy, skew};
             K.validate();
             return K;
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("skew") = 0.0)
      .def_static(
          "from_matrix", [](py::handle K) { return intrinsics_from(K); }, py::arg("K"),
          "From a 3x3 camera matrix; raises ValueError for another form or non-finite values.")
      .def_readwrite("fx", &Intrinsics::fx)
      .def_readwrite("fy", &Intrinsics::fy)
      .def_readwrite("cx", &Intrinsics::cx)
      .def_readwrite("cy", &Intrinsics::cy)
      .def_readwrite("skew", &Intrinsics::skew)
      .def("matrix", &Intrinsics::matrix, "The 3x3 matrix of Eq. (1).")
      .def("validate", &Intrinsics::validate)
      .def("__repr__", [](const Intrinsics& K) {
        return "Intrinsics(fx=" + std::to_string(K.fx) + ", fy=" + std::to_string(K.fy) +
               ", cx=" + std::to_string(K.cx) + ", cy=" + std::to_string(K.cy) +
               ", skew=" + std::to_string(K.skew) + ")";
      });

  py::class_<Frame>(
      m, "Frame",
      "One RGB-D frame. color, depth and gt_label are NumPy views of the frame's own pixels (no "
      "copy; writable, so a frame can be filled in place).")
      .def(py::init(&make_frame), py::arg("color"), py::arg("depth"), py::arg("K"),
           py::arg("depth_scale") = 1000.0, py::arg("gt_label") = py::none(), py::arg("id") = "",
           py::arg("index") = 0,
           "color (H, W, 3) uint8 RGB; depth (H, W) float32 metres or uint16 / depth_scale; K an "
           "Intrinsics or a "
           "3x3 matrix; gt_label (H, W) class id per pixel. The arrays are copied once into the "
           "frame.")
      .def_property_readonly(
          "color",
          [](py::object self) { return image_view(self.cast<Frame&>().color, self, true); })
      .def_property_readonly(
          "depth",
          [](py::object self) { return image_view(self.cast<Frame&>().depth, self, true); })
      .def_property_readonly("gt_label",
                             [](py::object self) -> py::object {
                               auto& f = self.cast<Frame&>();
                               if (!f.gt_label) return py::none();
                               return image_view(*f.gt_label, self, true);
                             })
      .def_property_readonly(
          "gt_poses",
          [](const Frame& f) {
            py::list out;
            for (const auto& p : f.gt_poses)
              out.append(py::make_tuple(p.class_id, Eigen::Matrix4d(p.T_cam_obj.matrix())));
            return out;
          },
          "[(class_id, 4x4 object-to-camera matrix, metres)], when the source has poses.")
      .def_readwrite("intrinsics", &Frame::intrinsics)
      .def_property_readonly("K", [](const Frame& f) { return f.intrinsics.matrix(); })
      .def_readwrite("id", &Frame::id)
      .def_readwrite("index", &Frame::index)
      .def_readonly("source", &Frame::source)
      .def_property_readonly("width", [](const Frame& f) { return f.depth.width; })
      .def_property_readonly("height", [](const Frame& f) { return f.depth.height; })
      .def("__repr__", [](const Frame& f) {
        return "Frame(id='" + f.id + "', index=" + std::to_string(f.index) + ", " +
               size_text(f.depth.width, f.depth.height) + (f.gt_label ? ", gt_label" : "") + ")";
      });

  py::class_<io::FrameSource>(
      m, "FrameSource",
      "A recording read in order; iterating starts from the first frame. Not thread-safe.")
      .def("__len__",
           [](const io::FrameSource& s) {
             const auto n = s.size();
             if (!n) throw py::type_error("a live source has no length");
             return *n;
           })
      .def("__iter__",
           [](py::object self) {
             self.cast<io::FrameSource&>().seek(0);
             return self;
           })
      .def("__next__",
           [](io::FrameSource& s) {
             auto f = next_frame(s);
             if (!f) throw py::stop_iteration();
             return std::move(*f);
           })
      .def("__getitem__",
           [](io::FrameSource& s, long long i) {
             const auto n = static_cast<long long>(s.size().value_or(0));
             if (i < 0) i += n;
             if (i < 0 || i >= n)
               throw py::index_error("frame " + std::to_string(i) + " of " + std::to_string(n));
             s.seek(static_cast<std::size_t>(i));
             return *next_frame(s);
           })
      .def("next", &next_frame, "The next frame, or None at the end.")
      .def("seek", &io::FrameSource::seek, py::arg("index"))
      .def_property_readonly("description", &io::FrameSource::description)
      .def_property_readonly("class_names", &io::FrameSource::class_names,
                             "Class names by 1-based id (entry 0 is ''); empty when unknown.")
      .def_property_readonly("models_dir", &io::FrameSource::models_dir)
      .def("__repr__", [](const io::FrameSource& s) {
        return "<objrecon.FrameSource " + s.description() + ">";
      });

  m.def(
      "open_source",
      [](const std::filesystem::path& path, const std::string& format, double depth_scale,
         const std::string& tum_intrinsics, double tum_max_dt) {
        io::SourceOptions o;
        o.path = path;
        o.format = io::parse_format(format);
        o.depth_scale = depth_scale;
        o.tum_intrinsics = tum_intrinsics;
        o.tum_max_dt = tum_max_dt;
        return io::open_source(o);
      },
      py::arg("path"), py::arg("format") = "auto",
      py::arg("depth_scale") = io::SourceOptions{}.depth_scale, py::arg("tum_intrinsics") = "",
      py::arg("tum_max_dt") = io::SourceOptions{}.tum_max_dt,
      "Opens a YCB-Video scene, a TUM RGB-D sequence or a plain color/ + depth/ folder (format "
      "auto|ycbv|tum|folder). "
      "Raises objrecon.IoError naming the file for bad input.");
}

}  // namespace objrecon::python
