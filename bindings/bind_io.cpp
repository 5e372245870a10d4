// Recording layout conversion (dsrsic/deinterleave.hpp) for dsrsic_cpp.io: validate the two arrays and the
// channel list (ValueError / TypeError naming the argument), release the GIL, run the blocked transpose.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "dsrsic/deinterleave.hpp"

namespace py = pybind11;

namespace {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// raw: (n, C) complex or (n, C, 2) integer I/Q, C-contiguous; out: (M, n) C-contiguous, writeable.
template <class In, class Out>
bool run(const py::array& raw, const std::vector<int>& channels, py::array& out) {
  const auto* in = static_cast<const In*>(raw.data());
  auto* dst = static_cast<Out*>(out.mutable_data());
  const std::ptrdiff_t n = raw.shape(0), C = raw.shape(1);
  const int M = static_cast<int>(channels.size());
  py::gil_scoped_release nogil;
  return dsrsic::deinterleave(in, n, C, channels.data(), M, dst, n);
}

bool deinterleave_py(const py::array& raw, const std::vector<int>& channels, py::array out) {
  const py::dtype dt = raw.dtype();
  const bool is_int = dt.is(py::dtype::of<std::int16_t>()) || dt.is(py::dtype::of<std::int8_t>());
  const bool is_c64 = dt.is(py::dtype::of<std::complex<float>>()), is_c128 = dt.is(py::dtype::of<std::complex<double>>());
  if (!is_int && !is_c64 && !is_c128)
    throw py::type_error("raw: expected int16 or int8 I/Q pairs, or complex64 / complex128 samples, got dtype " +
                         std::string(py::str(dt)));
  const int want_ndim = is_int ? 3 : 2;
  if (raw.ndim() != want_ndim || (is_int && raw.shape(2) != 2))
    throw py::value_error(std::string("raw: expected shape ") + (is_int ? "(samples, channels, 2)" : "(samples, channels)") +
                          " in time-major layout, got " + shape_of(raw));
  if (!(raw.flags() & py::array::c_style))
    throw py::value_error("raw: expected a C-contiguous array (time-major rows of every channel)");
  if (raw.shape(1) < 1) throw py::value_error("raw: expected at least one channel, got shape " + shape_of(raw));
  const py::ssize_t C = raw.shape(1), n = raw.shape(0);
  if (channels.empty()) throw py::value_error("channels: expected at least one channel index");
  for (std::size_t m = 0; m < channels.size(); ++m)
    if (channels[m] < 0 || channels[m] >= C)
      throw py::value_error("channels: index " + std::to_string(channels[m]) + " out of range, raw has " +
                            std::to_string(C) + " channel(s)");
  const bool want_c128 = is_c128;
  const py::dtype out_dt = want_c128 ? py::dtype::of<std::complex<double>>() : py::dtype::of<std::complex<float>>();
  if (!out.dtype().is(out_dt))
    throw py::type_error(std::string("out: expected dtype ") + (want_c128 ? "complex128" : "complex64") + " for raw dtype " +
                         std::string(py::str(dt)) + ", got " + std::string(py::str(out.dtype())));
  if (out.ndim() != 2 || out.shape(0) != static_cast<py::ssize_t>(channels.size()) || out.shape(1) != n)
    throw py::value_error("out: expected shape (" + std::to_string(channels.size()) + ", " + std::to_string(n) +
                          ") (selected channels x samples), got " + shape_of(out));
  if (!(out.flags() & py::array::c_style) || !out.writeable())
    throw py::value_error("out: expected a writeable C-contiguous array");
  if (dt.is(py::dtype::of<std::int16_t>())) return run<std::int16_t, std::complex<float>>(raw, channels, out);
  if (dt.is(py::dtype::of<std::int8_t>())) return run<std::int8_t, std::complex<float>>(raw, channels, out);
  if (is_c64) return run<std::complex<float>, std::complex<float>>(raw, channels, out);
  return run<std::complex<double>, std::complex<double>>(raw, channels, out);
}

}  // namespace

void bind_io(py::module_& m) {
  m.def("deinterleave", &deinterleave_py, py::arg("raw"), py::arg("channels"), py::arg("out"),
        "Time-major interleaved samples raw (n, C) complex or (n, C, 2) int16/int8 I/Q, C-contiguous, to out "
        "(len(channels), n) complex64 (complex128 for complex128 raw): out[m, k] = raw[k, channels[m]] "
        "(dsrsic/deinterleave.hpp). Returns True iff every converted sample is finite.");
}
