// Scalar and object argument policy of the bindings: every argument is taken as a Python object and converted
// here, so that a wrong type raises a TypeError naming the argument (instead of pybind11's generic
// "incompatible function arguments"), bool is refused where a number is expected, NumPy integers/floats/bools
// are accepted where Python ones are, an integer outside the C++ range is a ValueError naming the argument
// and its range, and an object whose __init__ never ran is refused (module.cpp guards __new__ as well).
#pragma once

#include <pybind11/pybind11.h>

#include <complex>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace dsrsic_bindings {

namespace py = pybind11;

inline std::string type_name(py::handle h) { return Py_TYPE(h.ptr())->tp_name; }

/// True for Python bool and numpy.bool_.
inline bool is_bool_like(py::handle h) {
  if (PyBool_Check(h.ptr())) return true;
  const std::string t = type_name(h);
  return t == "numpy.bool" || t == "numpy.bool_";
}

/// An integer (Python int or anything with __index__, e.g. NumPy integers; bool refused) in [lo, hi].
inline long long as_int(py::handle h, const std::string& name, long long lo, long long hi) {
  if (is_bool_like(h) || PyFloat_Check(h.ptr()) || !PyIndex_Check(h.ptr()))
    throw py::type_error(name + ": expected an integer, got " + type_name(h));
  py::object idx = py::reinterpret_steal<py::object>(PyNumber_Index(h.ptr()));
  if (!idx) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(idx.ptr(), &overflow);
  if (v == -1 && PyErr_Occurred()) throw py::error_already_set();
  if (overflow != 0 || v < lo || v > hi) {
    std::ostringstream os;
    os << name << ": expected an integer in [" << lo << ", " << hi << "], got " << std::string(py::str(idx));
    throw py::value_error(os.str());
  }
  return v;
}

/// A non-negative integer that fits 64 bits unsigned (seeds).
inline std::uint64_t as_uint64(py::handle h, const std::string& name) {
  if (is_bool_like(h) || PyFloat_Check(h.ptr()) || !PyIndex_Check(h.ptr()))
    throw py::type_error(name + ": expected an integer, got " + type_name(h));
  py::object idx = py::reinterpret_steal<py::object>(PyNumber_Index(h.ptr()));
  if (!idx) throw py::error_already_set();
  const unsigned long long v = PyLong_AsUnsignedLongLong(idx.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error(name + ": expected an integer in [0, 18446744073709551615], got " +
                          std::string(py::str(idx)));
  }
  return v;
}

/// An int argument of the C++ API (in [lo, hi], hi at most INT_MAX).
inline int as_int32(py::handle h, const std::string& name, int lo = std::numeric_limits<int>::min(),
                    int hi = std::numeric_limits<int>::max()) {
  return static_cast<int>(as_int(h, name, lo, hi));
}

/// A real number (Python int/float, NumPy integer/floating, any numbers.Real; bool refused). NaN and inf are
/// passed on: the C++ validation reports them with the valid range.
inline double as_real(py::handle h, const std::string& name) {
  if (!is_bool_like(h)) {
    if (PyFloat_Check(h.ptr())) return PyFloat_AS_DOUBLE(h.ptr());
    const bool real = PyIndex_Check(h.ptr()) ||
                      py::isinstance(h, py::module_::import("numbers").attr("Real"));
    if (real) {
      const double v = PyFloat_AsDouble(h.ptr());
      if (v == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        throw py::value_error(name + ": expected a real number within the double range, got " +
                              std::string(py::str(h)));
      }
      return v;
    }
  }
  throw py::type_error(name + ": expected a real number, got " + type_name(h));
}

/// A complex number (any numbers.Complex, NumPy complex included; bool refused).
inline std::complex<double> as_complex(py::handle h, const std::string& name) {
  if (!is_bool_like(h) && !PyFloat_Check(h.ptr()) && !PyIndex_Check(h.ptr()) &&
      py::isinstance(h, py::module_::import("numbers").attr("Complex"))) {
    const Py_complex c = PyComplex_AsCComplex(h.ptr());
    if (c.real == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw py::value_error(name + ": expected a complex number within the double range, got " +
                            std::string(py::str(h)));
    }
    return {c.real, c.imag};
  }
  if (is_bool_like(h) || !(PyFloat_Check(h.ptr()) || PyIndex_Check(h.ptr()) ||
                           py::isinstance(h, py::module_::import("numbers").attr("Real"))))
    throw py::type_error(name + ": expected a complex number, got " + type_name(h));
  return {as_real(h, name), 0.0};
}

/// The C++ value of a bound object of type T (TypeError naming the argument otherwise; ValueError if the
/// object's __init__ never ran).
template <class T>
const T& as_object(py::handle h, const std::string& name) {
  if (!py::isinstance<T>(h)) {
    const auto* ti = py::detail::get_type_info(typeid(T));
    throw py::type_error(name + ": expected " + std::string(ti ? ti->type->tp_name : "a bound object") + ", got " +
                         type_name(h));
  }
  auto* inst = reinterpret_cast<py::detail::instance*>(h.ptr());
  auto vh = inst->get_value_and_holder(py::detail::get_type_info(typeid(T)));
  if (!vh || vh.value_ptr() == nullptr)  // no C++ value (a reference to a member has one, but no holder)
    throw py::value_error(name + ": the " + type_name(h) + " object was never initialised (its __init__ did not run)");
  return *vh.template value_ptr<T>();
}

/// A sequence of bound T objects (TypeError naming the argument or the bad element).
template <class T>
std::vector<T> as_object_list(py::handle h, const std::string& name) {
  if (py::isinstance<T>(h))
    throw py::type_error(name + ": expected a sequence of " + type_name(h) + ", got a single one (wrap it in a list)");
  if (!PySequence_Check(h.ptr()) || PyUnicode_Check(h.ptr()) || PyBytes_Check(h.ptr()))
    throw py::type_error(name + ": expected a sequence, got " + type_name(h));
  py::sequence seq = py::reinterpret_borrow<py::sequence>(h);
  std::vector<T> out;
  const std::size_t n = seq.size();
  for (std::size_t i = 0; i < n; ++i) out.push_back(as_object<T>(seq[i], name + "[" + std::to_string(i) + "]"));
  return out;
}

}  // namespace dsrsic_bindings
