// Array policy of the bindings (HOUSE_STYLE 10): dispatch on dtype first (complex64 -> float path,
// every other numeric dtype -> complex128 path), then take a C-contiguous array, copying only when
// needed. Rank and shape are checked here so that the message names the argument.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <complex>
#include <sstream>
#include <string>

namespace dsrsic_bindings {

namespace py = pybind11;

inline bool is_complex64(const py::array& a) { return a.dtype().is(py::dtype::of<std::complex<float>>()); }

/// Rejects non-numeric dtypes with TypeError and wrong rank with ValueError.
inline void check_numeric(const py::array& a, const char* name, int ndim, const std::string& layout) {
  const char kind = a.dtype().kind();
  if (kind != 'c' && kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(std::string(name) + ": expected a numeric (complex) array, got dtype " +
                         std::string(py::str(a.dtype())));
  }
  if (a.ndim() != ndim) {
    std::ostringstream os;
    os << name << ": expected a " << ndim << "-D array " << layout << ", got " << a.ndim() << "-D";
    throw py::value_error(os.str());
  }
}

template <class T>
using CArray = py::array_t<std::complex<T>, py::array::c_style | py::array::forcecast>;

}  // namespace dsrsic_bindings
