// ULA, Sampling, Target, Grid, SearchGrid: plain validated value types (picklable).
#include <pybind11/complex.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"

namespace py = pybind11;
using namespace dsrsic;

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
}  // namespace

void bind_geometry(py::module_& m) {
  py::class_<Ula>(m, "ULA", "Uniform linear array; element 0 is the phase reference.")
      .def(py::init<int, double, double>(), py::arg("n_sensors"), py::arg("spacing"), py::arg("wavelength"))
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
                      [](py::tuple t) { return Ula(t[0].cast<int>(), t[1].cast<double>(), t[2].cast<double>()); }));

  py::class_<Sampling>(m, "Sampling", "Uniform sampling of one CPI, t_k = k / fs (t = 0 at the CPI start).")
      .def(py::init<double, int>(), py::arg("fs"), py::arg("n_snapshots"))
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
                      [](py::tuple t) { return Sampling(t[0].cast<double>(), t[1].cast<int>()); }));

  py::class_<Target>(m, "Target", "One target of the SPEC signal model.")
      .def(py::init<double, double, double, double, std::complex<double>, double>(), py::arg("theta0_deg"),
           py::arg("omega_e") = 0.0, py::arg("v_r") = 0.0, py::arg("a_r") = 0.0,
           py::arg("amplitude") = std::complex<double>(1.0, 0.0), py::kw_only(), py::arg("j_r") = 0.0)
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
          [](py::tuple t) {
            return Target(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(), t[3].cast<double>(),
                          t[4].cast<std::complex<double>>(), t.size() > 5 ? t[5].cast<double>() : 0.0);
          }));

  py::class_<Grid>(m, "Grid", "n uniformly spaced points from lo to hi, both included (n = 1 needs lo == hi).")
      .def(py::init<double, double, int>(), py::arg("lo"), py::arg("hi"), py::arg("n"))
      .def_readonly("lo", &Grid::lo)
      .def_readonly("hi", &Grid::hi)
      .def_readonly("n", &Grid::n)
      .def_property_readonly("step", &Grid::step, "(hi - lo) / (n - 1), 0 for n = 1")
      .def("points", &Grid::points, "the grid points as a list")
      .def("__repr__", &repr<Grid>)
      .def(py::pickle([](const Grid& g) { return py::make_tuple(g.lo, g.hi, g.n); },
                      [](py::tuple t) { return Grid(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<int>()); }));

  const SearchGrid defaults;
  py::class_<SearchGrid>(m, "SearchGrid", "The four search grids (theta0 [deg], omega_e [1/s], v_r [m/s], a_r [m/s^2]).")
      .def(py::init<Grid, Grid, Grid, Grid>(), py::arg("theta0_deg") = defaults.theta0_deg,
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
                      [](py::tuple t) {
                        return SearchGrid(t[0].cast<Grid>(), t[1].cast<Grid>(), t[2].cast<Grid>(),
                                          t[3].cast<Grid>());
                      }));
}
