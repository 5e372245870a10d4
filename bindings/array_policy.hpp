// Array policy of the bindings (HOUSE_STYLE 10): dispatch on dtype first (complex64 -> float path,
// complex128 and the other complex dtypes -> complex128 path; real and integer data are refused), then
// take a C-contiguous array, copying only when needed. Rank and shape are checked here so that the
// message names the argument.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <complex>
#include <sstream>
#include <string>

namespace dsrsic_bindings {

namespace py = pybind11;

inline bool is_complex64(const py::array& a) { return a.dtype().is(py::dtype::of<std::complex<float>>()); }

/// Rejects every non-complex dtype with TypeError (a real or integer X is refused: the data model is
/// complex baseband, and a real signal, whose spectrum is symmetric, yields a mirrored ghost pair of every
/// target; passing it on purpose takes an explicit X.astype(complex)) and a wrong rank with ValueError.
inline void check_numeric(const py::array& a, const char* name, int ndim, const std::string& layout) {
  const char kind = a.dtype().kind();
  if (kind != 'c') {
    const std::string dtype = py::str(a.dtype());
    const bool real = kind == 'f' || kind == 'i' || kind == 'u' || kind == 'b';
    throw py::type_error(std::string(name) + ": expected a complex array (complex128 or complex64), got dtype " +
                         dtype +
                         (real ? std::string("; a real-valued signal has a symmetric spectrum and yields a "
                                             "mirrored ghost of every target: to pass one on purpose, convert "
                                             "it explicitly with ") +
                                     name + ".astype(complex)"
                               : std::string()));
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

#include <unistd.h>

#include <cstdint>

namespace dsrsic_bindings {

/// Physical memory of the machine [bytes] (0 if unknown).
inline std::uint64_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) : 0;
}

/// Throws MemoryError naming `what`, its shape and byte size when a rows x cols array of `elem_bytes`
/// elements overflows 64 bits or exceeds the machine's physical memory: refused up front instead of an
/// over-committed allocation that the kernel's OOM killer would end (with the machine's other processes).
inline void check_allocation(const std::string& what, long long rows, long long cols, std::size_t elem_bytes) {
  unsigned long long bytes = 0;
  const bool overflow = __builtin_mul_overflow(static_cast<unsigned long long>(rows),
                                               static_cast<unsigned long long>(cols), &bytes) ||
                        __builtin_mul_overflow(bytes, static_cast<unsigned long long>(elem_bytes), &bytes);
  const std::uint64_t phys = physical_memory_bytes();
  if (overflow || (phys > 0 && bytes > phys)) {
    std::ostringstream os;
    os << what << ": cannot allocate an array of shape (" << rows << ", " << cols << ") of " << elem_bytes
       << "-byte elements (";
    if (overflow)
      os << "more than 2^64 bytes";
    else
      os << bytes << " bytes";
    os << "), more than the " << phys << " bytes of physical memory of this machine";
    PyErr_SetString(PyExc_MemoryError, os.str().c_str());
    throw py::error_already_set();
  }
}

/// `x` as a C-contiguous complex<T> array (copy only when needed). A failed conversion reports its cause:
/// MemoryError naming `name`, the shape and the byte size of the copy when NumPy cannot allocate it (e.g. a
/// huge broadcast view), TypeError otherwise.
template <class T>
CArray<T> to_c_array(const py::array& x, const char* name) {
  std::uint64_t elems = 1;
  for (py::ssize_t i = 0; i < x.ndim(); ++i) elems *= static_cast<std::uint64_t>(x.shape(i));
  py::object c;
  try {
    c = py::module_::import("numpy").attr("ascontiguousarray")(x, py::dtype::of<std::complex<T>>());
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_MemoryError)) throw py::type_error(std::string(name) + ": cannot convert to a complex array");
    std::ostringstream os;
    os << name << ": cannot allocate a C-contiguous complex" << 8 * sizeof(std::complex<T>) << " copy of shape (";
    for (py::ssize_t i = 0; i < x.ndim(); ++i) os << (i ? ", " : "") << x.shape(i);
    os << ") (" << elems * sizeof(std::complex<T>) << " bytes)";
    PyErr_SetString(PyExc_MemoryError, os.str().c_str());
    throw py::error_already_set();
  }
  CArray<T> a = CArray<T>::ensure(c);
  if (!a) throw py::type_error(std::string(name) + ": cannot convert to a complex array");
  return a;
}

}  // namespace dsrsic_bindings
