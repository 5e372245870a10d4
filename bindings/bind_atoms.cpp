// Atoms (Eqs. 17, 25, 28), the seeded simulator and the automatic decimation factor.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "dsrsic/atoms.hpp"
#include "dsrsic/estimator.hpp"
#include "dsrsic/simulate.hpp"

namespace py = pybind11;
using namespace dsrsic;

void bind_atoms(py::module_& m) {
  m.def("time_atom", &time_atom, py::arg("ula"), py::arg("sampling"), py::arg("v_r"), py::arg("a_r"),
        py::call_guard<py::gil_scoped_release>());
  m.def("steering_atom", &steering_atom, py::arg("ula"), py::arg("sampling"), py::arg("theta0_deg"),
        py::arg("omega_e"), py::call_guard<py::gil_scoped_release>());
  m.def("full_atom", &full_atom, py::arg("ula"), py::arg("sampling"), py::arg("theta0_deg"), py::arg("omega_e"),
        py::arg("v_r"), py::arg("a_r"), py::call_guard<py::gil_scoped_release>());
  m.def("simulate", &simulate, py::arg("ula"), py::arg("sampling"), py::arg("targets"), py::arg("noise_power"),
        py::arg("seed"), py::arg("n_threads") = 0, py::call_guard<py::gil_scoped_release>());
  m.def("decimation_factor", &decimation_factor, py::arg("ula"), py::arg("sampling"), py::arg("grid"),
        py::arg("max_loss_db"));
}
