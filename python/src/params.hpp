// The stages' parameter structs as Python classes: keyword arguments in, the C++ defaults kept,
// validated by the struct's own validate(). Fields keep their C++ names (lambda -> lambda_);
// enum fields take and give their strings ("surface", "cluster", ...).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace objrecon::python {

namespace py = pybind11;

void bind_params(py::module_& m);

/// Sets the fields named in `kwargs` on the bound parameter object `target`; a nested parameter
/// field also takes a dict. Throws py::type_error naming an unknown parameter.
void apply_kwargs(py::object& target, const py::dict& kwargs);

/// A dict of keyword arguments: None = empty; anything but a dict throws py::type_error naming
/// `what`.
[[nodiscard]] py::dict kwargs_arg(py::handle obj, const char* what);

/// Parameters of type T from `obj` (None = the defaults, a T, or a dict of fields) updated by
/// `kwargs`, then validated (std::invalid_argument -> ValueError).
template <typename T>
[[nodiscard]] T params_arg(py::handle obj, const py::dict& kwargs = py::dict()) {
  py::object o;
  if (obj.is_none()) {
    o = py::cast(T{});
  } else if (py::isinstance<T>(obj)) {
    o = py::cast(obj.cast<T>());  // a copy: the caller's object is not changed
  } else if (py::isinstance<py::dict>(obj)) {
    o = py::cast(T{});
    apply_kwargs(o, py::reinterpret_borrow<py::dict>(obj));
  } else {
    throw py::type_error("expected " +
                         py::str(py::type::of<T>().attr("__name__")).cast<std::string>() +
                         ", a dict of its fields or None, got " +
                         py::str(obj.get_type().attr("__name__")).cast<std::string>());
  }
  apply_kwargs(o, kwargs);
  T t = o.cast<T>();
  t.validate();
  return t;
}

}  // namespace objrecon::python
