// The private compiled module dsrsic_cpp._core. Each bind_*.cpp registers one component; no maths here.
// Module-wide policies registered here:
// - std::bad_alloc -> MemoryError with a message (instead of the bare "std::bad_alloc");
// - __new__ guard: every bound class refuses cls.__new__(cls) (an object whose C++ value is never constructed
//   and whose use would read unconstructed memory); construction cls(...) and pickling/copying are unchanged;
// - the OpenMP fork handler (dsrsic/detail/openmp.hpp) is registered at import;
// - Ctrl-C: the interrupt hook of dsrsic/detail/interrupt.hpp runs PyErr_CheckSignals() on the main thread
//   (the GIL re-acquired for it), and dsrsic::detail::Interrupted becomes the exception the signal handler
//   raised (KeyboardInterrupt for SIGINT). A SIGINT stops every dsrsic call running in the process.
#include <pybind11/pybind11.h>

#include <new>
#include <string>

#include "dsrsic/errors.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/version.hpp"

namespace py = pybind11;

void bind_geometry(py::module_& m);
void bind_options(py::module_& m);
void bind_atoms(py::module_& m);
void bind_estimator(py::module_& m);
void bind_crb(py::module_& m);
void bind_methods(py::module_& m);
void bind_io(py::module_& m);

namespace {

/// Thread identifier of the interpreter's main thread (the only one Python runs signal handlers on).
unsigned long g_main_thread = 0;

/// The exception raised by the signal handler that stopped the last main-thread call (restored by the
/// translator; owned references, accessed with the GIL held).
PyObject* g_stop_type = nullptr;
PyObject* g_stop_value = nullptr;
PyObject* g_stop_traceback = nullptr;

/// The interrupt hook (dsrsic/detail/interrupt.hpp): false at once off the main thread; on it, runs the
/// pending signal handlers with the GIL re-acquired and keeps the exception one of them raised.
bool python_interrupt_hook() {
  if (PyThread_get_thread_ident() != g_main_thread) return false;
  const PyGILState_STATE state = PyGILState_Ensure();
  const bool stop = PyErr_CheckSignals() != 0;
  if (stop) {
    Py_CLEAR(g_stop_type);
    Py_CLEAR(g_stop_value);
    Py_CLEAR(g_stop_traceback);
    PyErr_Fetch(&g_stop_type, &g_stop_value, &g_stop_traceback);
  }
  PyGILState_Release(state);
  return stop;
}

/// Raises dsrsic_cpp.NonFiniteInputError(e.what(), cpi, sensor, sample) (python/dsrsic_cpp/_errors.py; None
/// where e has -1). The translator runs with the GIL held.
void set_non_finite_error(const dsrsic::NonFiniteInput& e) {
  const auto index = [](long long v) { return v < 0 ? py::none() : py::object(py::int_(v)); };
  try {
    const py::object cls = py::module_::import("dsrsic_cpp._errors").attr("NonFiniteInputError");
    const py::object err = cls(e.what(), index(e.cpi()), index(e.sensor()), index(e.sample()));
    PyErr_SetObject(cls.ptr(), err.ptr());
  } catch (py::error_already_set&) {  // the package is not importable: a plain ValueError
    PyErr_SetString(PyExc_ValueError, e.what());
  }
}

/// Sets the Python error of an interrupted call: the signal handler's exception on the main thread,
/// KeyboardInterrupt on another thread (whose call was stopped by the process-wide flag).
void set_interrupt_error() {
  dsrsic::detail::clear_interrupt();
  if (PyThread_get_thread_ident() == g_main_thread && g_stop_type != nullptr) {
    PyErr_Restore(g_stop_type, g_stop_value, g_stop_traceback);  // steals the references
    g_stop_type = g_stop_value = g_stop_traceback = nullptr;
    return;
  }
  PyErr_SetNone(PyExc_KeyboardInterrupt);
}

/// True for pybind11's shared base type of bound classes (pybind11_builtins.pybind11_object).
bool is_pybind_base(py::handle h) {
  return PyType_Check(h.ptr()) && std::string(reinterpret_cast<PyTypeObject*>(h.ptr())->tp_name).find(
                                      "pybind11_object") != std::string::npos;
}

/// True for a class created by pybind11 in this module.
bool is_bound_class(py::handle h) {
  return PyType_Check(h.ptr()) && py::detail::get_type_info(reinterpret_cast<PyTypeObject*>(h.ptr())) != nullptr;
}

/// The same guard for the path that bypasses the class's own `__new__`: `pybind11_object.__new__(cls)`
/// (the shared pybind11 base type) would also make an object without a C++ value, whose methods then read
/// unconstructed memory. The base's `__new__` entry becomes a forwarder that refuses a class of this
/// module (or a subclass of one) and calls the original for every other class, so other pybind11 modules
/// (and their pickling through `cls.__new__`) are unaffected. Installed once per process.
void guard_base_new(py::module_& m) {
  py::list ours;
  for (auto item : m.attr("__dict__").cast<py::dict>())
    if (is_bound_class(item.second)) ours.append(item.second);
  if (ours.empty()) return;
  py::handle base = reinterpret_cast<PyObject*>(reinterpret_cast<PyTypeObject*>(ours[0].ptr())->tp_base);
  if (!is_pybind_base(base) || py::hasattr(base, "_dsrsic_new_guard")) return;
  py::object original = base.attr("__new__");
  py::tuple classes(ours);
  py::cpp_function forward(
      [original, classes](py::handle cls, py::args args, py::kwargs kwargs) -> py::object {
        if (PyType_Check(cls.ptr()) && PyObject_IsSubclass(cls.ptr(), classes.ptr()) == 1) {
          const std::string name = reinterpret_cast<PyTypeObject*>(cls.ptr())->tp_name;
          throw py::type_error(name + ".__new__: refused (through the pybind11 base type), an object made by "
                                      "__new__ alone holds no C++ value; construct it as " + name + "(...)");
        }
        return original(cls, *args, **kwargs);
      },
      py::name("__new__"));
  auto* type = reinterpret_cast<PyTypeObject*>(base.ptr());
  PyDict_SetItemString(type->tp_dict, "__new__", forward.ptr());
  PyDict_SetItemString(type->tp_dict, "_dsrsic_new_guard", Py_True);
  PyType_Modified(type);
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
  guard_base_new(m);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "dsrsic compiled core (private: use the dsrsic_cpp package)";
  m.attr("__version__") = dsrsic::version();
  (void)dsrsic::detail::register_fork_handler();
  g_main_thread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
  dsrsic::detail::set_interrupt_hook(&python_interrupt_hook);
  // Private switch of the hook (benchmarks/bench_interrupt.py measures the cost of the polling with it).
  m.def(
      "_set_interrupt_polling",
      [](bool on) { dsrsic::detail::set_interrupt_hook(on ? &python_interrupt_hook : nullptr); },
      py::arg("on"));
#if defined(__unix__) || defined(__APPLE__)
  // a child forked from another thread has that thread as its main thread (Python's view as well)
  pthread_atfork(nullptr, nullptr, [] { g_main_thread = PyThread_get_thread_ident(); });
#endif
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const dsrsic::NonFiniteInput& e) {
      set_non_finite_error(e);
    } catch (const dsrsic::detail::Interrupted&) {
      set_interrupt_error();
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
  bind_io(m);
  guard_new(m);
}
