// The private compiled module dsrsic_cpp._core. Each bind_*.cpp registers one component; no maths here.
// Module-wide policies registered here:
// - std::bad_alloc -> MemoryError with a message (instead of the bare "std::bad_alloc");
// - __new__ guard: every bound class refuses cls.__new__(cls) (an object whose C++ value is never constructed
//   and whose use would read unconstructed memory); construction cls(...) and pickling/copying are unchanged;
// - the OpenMP fork handler (dsrsic/detail/openmp.hpp) is registered at import.
#include <pybind11/pybind11.h>

#include <new>
#include <string>

#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/version.hpp"

namespace py = pybind11;

void bind_geometry(py::module_& m);
void bind_options(py::module_& m);
void bind_atoms(py::module_& m);
void bind_estimator(py::module_& m);
void bind_crb(py::module_& m);
void bind_methods(py::module_& m);

namespace {

/// True for a class created by pybind11 in this module.
bool is_bound_class(py::handle h) {
  return PyType_Check(h.ptr()) && py::detail::get_type_info(reinterpret_cast<PyTypeObject*>(h.ptr())) != nullptr;
}

/// Replaces `__new__` in the dictionary of every bound class of `m` by a function that raises TypeError, and
/// (picklable classes) `__reduce__` by one that rebuilds the object as cls(*state) (pickle and copy would
/// otherwise go through `cls.__new__`). The C slot tp_new is left as it is: the dict
/// entry is written without a slot update, so `cls(...)` (type.__call__ -> tp_new -> __init__) is unaffected
/// and only an explicit `cls.__new__(cls)` (or a Python subclass's `super().__new__`) is refused.
void guard_new(py::module_& m) {
  for (auto item : m.attr("__dict__").cast<py::dict>()) {
    py::handle cls = item.second;
    if (!is_bound_class(cls)) continue;
    auto* type = reinterpret_cast<PyTypeObject*>(cls.ptr());
    const std::string name = type->tp_name;
    py::cpp_function refuse(
        [name](py::args, py::kwargs) -> py::object {
          throw py::type_error(name + ".__new__: refused, an object made by __new__ alone holds no C++ value; "
                                      "construct it as " + name + "(...)");
        },
        py::name("__new__"));
    PyDict_SetItemString(type->tp_dict, "__new__", refuse.ptr());
    if (py::hasattr(cls, "__setstate__")) {
      // pickle/copy rebuild the object as cls(*state): the pickled state of every picklable bound class is
      // its constructor's argument tuple (enums: the integer value), so the constructor validates it again.
      py::cpp_function reduce(
          [](py::handle self) {
            py::object state = self.attr("__getstate__")();
            py::tuple args = py::isinstance<py::tuple>(state) ? py::reinterpret_borrow<py::tuple>(state)
                                                              : py::make_tuple(state);
            return py::make_tuple(py::type::handle_of(self), args);
          },
          py::is_method(cls), py::name("__reduce__"));
      PyDict_SetItemString(type->tp_dict, "__reduce__", reduce.ptr());
    }
    PyType_Modified(type);
  }
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "dsrsic compiled core (private: use the dsrsic_cpp package)";
  m.attr("__version__") = dsrsic::version();
  (void)dsrsic::detail::register_fork_handler();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::bad_alloc& e) {
      PyErr_SetString(PyExc_MemoryError,
                      (std::string("dsrsic: a C++ allocation failed (") + e.what() +
                       "): the inputs need more memory than is available; reduce the array, grid or batch size")
                          .c_str());
    }
  });
  bind_geometry(m);
  bind_options(m);
  bind_atoms(m);
  bind_estimator(m);
  bind_crb(m);
  bind_methods(m);
  guard_new(m);
}
