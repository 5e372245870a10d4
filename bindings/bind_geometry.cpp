// ULA, Sampling, Target, Grid, SearchGrid: plain validated value types (picklable).
#include <pybind11/complex.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "arg_policy.hpp"

namespace py = pybind11;
using namespace dsrsic;
using dsrsic_bindings::as_complex;
using dsrsic_bindings::as_int32;
using dsrsic_bindings::as_object;
using dsrsic_bindings::as_real;

namespace {
template <class T>
std::string repr(const T& v);
template <>
std::string repr(const Grid& g) {
  std::ostringstream os;
  os.precision(17);
  os << "Grid(lo=" << g.lo << ", hi=" << g.hi << ", n=" << g.n << ")";
  return os.str();
}
// Constructors from Python objects: every argument converted by arg_policy.hpp (named TypeError/ValueError).
Ula make_ula(py::handle n, py::handle d, py::handle lam) {
  return Ula(as_int32(n, "n_sensors", 1), as_real(d, "spacing"), as_real(lam, "wavelength"));
}
Sampling make_sampling(py::handle fs, py::handle k) { return Sampling(as_real(fs, "fs"), as_int32(k, "n_snapshots", 1)); }
Target make_target(py::handle th, py::handle w, py::handle v, py::handle a, py::handle amp, py::handle jerk) {
  return Target(as_real(th, "theta0_deg"), as_real(w, "omega_e"), as_real(v, "v_r"), as_real(a, "a_r"),
                as_complex(amp, "amplitude"), as_real(jerk, "j_r"));
}
Grid make_grid(py::handle lo, py::handle hi, py::handle n) {
  return Grid(as_real(lo, "lo"), as_real(hi, "hi"), as_int32(n, "Grid.n", 1, kMaxGridPoints));
}
SearchGrid make_search_grid(py::handle th, py::handle w, py::handle v, py::handle a) {
  return SearchGrid(as_object<Grid>(th, "theta0_deg"), as_object<Grid>(w, "omega_e"), as_object<Grid>(v, "v_r"),
                    as_object<Grid>(a, "a_r"));
}
void check_state(const py::tuple& t, std::size_t n, const char* cls) {
  if (t.size() != n)
    throw py::value_error(std::string(cls) + ".__setstate__: expected a tuple of " + std::to_string(n) +
                          " values, got " + std::to_string(t.size()));
}
}  // namespace

void bind_geometry(py::module_& m) {
  py::class_<Ula>(m, "ULA", "Uniform linear array; element 0 is the phase reference.")
      .def(py::init(&make_ula), py::arg("n_sensors"), py::arg("spacing"), py::arg("wavelength"),
           "n_sensors: int >= 1; spacing d [m] and wavelength lambda [m]: finite > 0 (2 pi / lambda finite)")
      .def_readonly("n_sensors", &Ula::n_sensors, "M, number of elements (>= 1)")
      .def_readonly("spacing", &Ula::spacing, "d, element spacing [m] (> 0)")
      .def_readonly("wavelength", &Ula::wavelength, "lambda, carrier wavelength [m] (> 0)")
      .def_property_readonly("wavenumber", &Ula::wavenumber, "k0 = 2 pi / lambda [rad/m]")
      .def("__repr__",
           [](const Ula& u) {
             std::ostringstream os;
             os.precision(17);
             os << "ULA(n_sensors=" << u.n_sensors << ", spacing=" << u.spacing << ", wavelength=" << u.wavelength
                << ")";
             return os.str();
           })
      .def(py::pickle([](const Ula& u) { return py::make_tuple(u.n_sensors, u.spacing, u.wavelength); },
                      [](const py::tuple& t) {
                        check_state(t, 3, "ULA");
                        return make_ula(t[0], t[1], t[2]);
                      }));

  py::class_<Sampling>(m, "Sampling", "Uniform sampling of one CPI, t_k = k / fs (t = 0 at the CPI start).")
      .def(py::init(&make_sampling), py::arg("fs"), py::arg("n_snapshots"),
           "fs [Hz]: finite > 0 (1 / fs and K / fs finite); n_snapshots K: int >= 1")
      .def_readonly("fs", &Sampling::fs, "sampling rate [Hz] (> 0)")
      .def_readonly("n_snapshots", &Sampling::n_snapshots, "K, snapshots per CPI (>= 1)")
      .def_property_readonly("duration", &Sampling::duration, "T_CPI = K / fs [s]")
      .def("__repr__",
           [](const Sampling& s) {
             std::ostringstream os;
             os.precision(17);
             os << "Sampling(fs=" << s.fs << ", n_snapshots=" << s.n_snapshots << ")";
             return os.str();
           })
      .def(py::pickle([](const Sampling& s) { return py::make_tuple(s.fs, s.n_snapshots); },
                      [](const py::tuple& t) {
                        check_state(t, 2, "Sampling");
                        return make_sampling(t[0], t[1]);
                      }));

  py::class_<Target>(m, "Target", "One target of the SPEC signal model.")
      .def(py::init(&make_target), py::arg("theta0_deg"), py::arg("omega_e") = 0.0, py::arg("v_r") = 0.0,
           py::arg("a_r") = 0.0, py::arg("amplitude") = std::complex<double>(1.0, 0.0), py::arg("j_r") = 0.0)
      .def_readonly("theta0_deg", &Target::theta0_deg, "DOA at t = 0 from broadside [deg], in [-90, 90]")
      .def_readonly("omega_e", &Target::omega_e, "drift rate of sin(theta) [1/s]")
      .def_readonly("v_r", &Target::v_r, "bistatic range rate [m/s]")
      .def_readonly("a_r", &Target::a_r, "bistatic range acceleration [m/s^2]")
      .def_readonly("amplitude", &Target::amplitude, "complex amplitude alpha")
      .def_readonly("j_r", &Target::j_r,
                    "bistatic range jerk [m/s^3]: a j_r t^3 / 6 range term only the simulator models (Exp. 3)")
      .def("__repr__",
           [](const Target& t) {
             std::ostringstream os;
             os.precision(10);
             os << "Target(theta0_deg=" << t.theta0_deg << ", omega_e=" << t.omega_e << ", v_r=" << t.v_r
                << ", a_r=" << t.a_r << ", amplitude=(" << t.amplitude.real() << "+" << t.amplitude.imag()
                << "j)";
             if (t.j_r != 0.0) os << ", j_r=" << t.j_r;
             os << ")";
             return os.str();
           })
      .def(py::pickle(
          [](const Target& t) {
            return py::make_tuple(t.theta0_deg, t.omega_e, t.v_r, t.a_r, t.amplitude, t.j_r);
          },
          [](const py::tuple& t) {
            check_state(t, 6, "Target");
            return make_target(t[0], t[1], t[2], t[3], t[4], t[5]);
          }));

  py::class_<Grid>(m, "Grid", "n uniformly spaced points from lo to hi, both included (n = 1 needs lo == hi).")
      .def(py::init(&make_grid), py::arg("lo"), py::arg("hi"), py::arg("n"),
           "lo <= hi finite, hi - lo finite; n: int in [1, 2^24], n = 1 <=> lo == hi; points distinct")
      .def_readonly("lo", &Grid::lo)
      .def_readonly("hi", &Grid::hi)
      .def_readonly("n", &Grid::n)
      .def_property_readonly("step", &Grid::step, "(hi - lo) / (n - 1), 0 for n = 1")
      .def("points", &Grid::points, "the grid points as a list")
      .def("__repr__", &repr<Grid>)
      .def(py::pickle([](const Grid& g) { return py::make_tuple(g.lo, g.hi, g.n); },
                      [](const py::tuple& t) {
                        check_state(t, 3, "Grid");
                        return make_grid(t[0], t[1], t[2]);
                      }));

  const SearchGrid defaults;
  py::class_<SearchGrid>(m, "SearchGrid", "The four search grids (theta0 [deg], omega_e [1/s], v_r [m/s], a_r [m/s^2]).")
      .def(py::init(&make_search_grid), py::arg("theta0_deg") = defaults.theta0_deg,
           py::arg("omega_e") = defaults.omega_e, py::arg("v_r") = defaults.v_r, py::arg("a_r") = defaults.a_r)
      .def_readonly("theta0_deg", &SearchGrid::theta0_deg)
      .def_readonly("omega_e", &SearchGrid::omega_e)
      .def_readonly("v_r", &SearchGrid::v_r)
      .def_readonly("a_r", &SearchGrid::a_r)
      .def_property_readonly("size", &SearchGrid::size, "N_theta * N_omega * N_v * N_a")
      .def("__repr__",
           [](const SearchGrid& g) {
             return "SearchGrid(theta0_deg=" + repr(g.theta0_deg) + ", omega_e=" + repr(g.omega_e) +
                    ", v_r=" + repr(g.v_r) + ", a_r=" + repr(g.a_r) + ")";
           })
      .def(py::pickle([](const SearchGrid& g) { return py::make_tuple(g.theta0_deg, g.omega_e, g.v_r, g.a_r); },
                      [](const py::tuple& t) {
                        check_state(t, 4, "SearchGrid");
                        return make_search_grid(t[0], t[1], t[2], t[3]);
                      }));

  // Default grid of an array and a CPI, and the off-grid resolution of a grid (dsrsic/grid.hpp).
  m.def(
      "default_grid",
      [](py::handle u, py::handle s) {
        const Ula& ula = as_object<Ula>(u, "ula");
        const Sampling& sampling = as_object<Sampling>(s, "sampling");
        return default_grid(ula, sampling);
      },
      py::arg("ula"), py::arg("sampling"));
  m.def(
      "grid_resolution",
      [](py::handle u, py::handle s, py::handle g) {
        const auto res = grid_resolution(as_object<Ula>(u, "ula"), as_object<Sampling>(s, "sampling"),
                                         as_object<SearchGrid>(g, "grid"));
        py::list out;
        for (const AxisResolution& r : res) out.append(py::make_tuple(r.axis, r.step, r.worst_loss_db, r.cell));
        return out;
      },
      py::arg("ula"), py::arg("sampling"), py::arg("grid"));
}
