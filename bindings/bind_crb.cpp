// Cramer-Rao bound: Param enum, CrbOptions, TargetBound, CrbResult and crb() (GIL released); the
// reference-frame conversions (dsrsic/reference_frame.hpp).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "arg_policy.hpp"
#include "dsrsic/crb.hpp"

namespace py = pybind11;
using namespace dsrsic;
using namespace dsrsic_bindings;

void bind_crb(py::module_& m) {
  py::enum_<Param>(m, "Param", "Target parameter that can be declared known in crb().")
      .value("theta0_deg", Param::Theta0)
      .value("omega_e", Param::OmegaE)
      .value("v_r", Param::VR)
      .value("a_r", Param::AR);
  py::class_<CrbOptions>(m, "CrbOptions", "Options of crb(); defaults are those of the C++ struct.")
      .def(py::init<>())
      .def_property(
          "noise_power", [](const CrbOptions& o) { return o.noise_power; },
          [](CrbOptions& o, py::handle v) { o.noise_power = as_real(v, "noise_power"); },
          "sigma^2, noise variance per complex sample, finite > 0 (2 / sigma^2 finite)")
      .def_readwrite("known", &CrbOptions::known, "parameters known for every target (unique)")
      .def_property(
          "reference_epoch", [](const CrbOptions& o) { return o.reference_epoch; },
          [](CrbOptions& o, py::handle v) { o.reference_epoch = as_real(v, "reference_epoch"); },
          "t_ref [s], finite (0 = paper)")
      .def_property(
          "reference_element", [](const CrbOptions& o) { return o.reference_element; },
          [](CrbOptions& o, py::handle v) { o.reference_element = as_real(v, "reference_element"); },
          "m_ref, sensor index in [0, M-1] (0 = paper)")
      .def("validate", &CrbOptions::validate);
  py::class_<TargetBound>(m, "TargetBound", "CRB standard deviations of one target (0: known, inf: unidentifiable).")
      .def_readonly("theta0_deg", &TargetBound::theta0_deg, "std of theta0 [deg]")
      .def_readonly("omega_e", &TargetBound::omega_e, "std of omega_e [1/s]")
      .def_readonly("v_r", &TargetBound::v_r, "std of v_r [m/s]")
      .def_readonly("a_r", &TargetBound::a_r, "std of a_r [m/s^2]")
      .def("__repr__", [](const TargetBound& b) {
        std::ostringstream os;
        os.precision(10);
        os << "TargetBound(theta0_deg=" << b.theta0_deg << ", omega_e=" << b.omega_e << ", v_r=" << b.v_r
           << ", a_r=" << b.a_r << ")";
        return os.str();
      });
  py::class_<CrbResult>(m, "CrbResult")
      .def_readonly("targets", &CrbResult::targets)
      .def_readonly("reference_epoch", &CrbResult::reference_epoch)
      .def_readonly("reference_element", &CrbResult::reference_element)
      .def_readonly("fim", &CrbResult::fim,
                    "full 6P x 6P FIM, order (theta0 [rad], omega_e, v_r, a_r, Re, Im) per target")
      .def_readonly("covariance", &CrbResult::covariance,
                    "inverse of the reduced FIM embedded in 6P x 6P (0 for known, inf diagonal if unidentifiable)");
  m.def(
      "cpi_centre", [](py::handle s) { return cpi_centre(as_object<Sampling>(s, "sampling")); }, py::arg("sampling"),
      "mean sample time (K-1)/(2 fs) [s]");
  m.def(
      "phase_centre", [](py::handle u) { return phase_centre(as_object<Ula>(u, "ula")); }, py::arg("ula"),
      "phase centre (M-1)/2 (sensor index)");
  m.def(
      "to_reference",
      [](py::handle u, py::handle t, py::handle e, py::handle r) {
        return to_reference(as_object<Ula>(u, "ula"), as_object<Target>(t, "target"), as_real(e, "reference_epoch"),
                            as_real(r, "reference_element"));
      },
      py::arg("ula"), py::arg("target"), py::arg("reference_epoch"), py::arg("reference_element"),
      "paper-convention Target -> the Target at the reference");
  m.def(
      "from_reference",
      [](py::handle u, py::handle t, py::handle e, py::handle r) {
        return from_reference(as_object<Ula>(u, "ula"), as_object<Target>(t, "target"),
                              as_real(e, "reference_epoch"), as_real(r, "reference_element"));
      },
      py::arg("ula"), py::arg("target"), py::arg("reference_epoch"), py::arg("reference_element"),
      "Target at the reference -> paper convention");
  m.def(
      "crb",
      [](py::handle u, py::handle s, py::handle t, py::handle o) {
        const Ula& ula = as_object<Ula>(u, "ula");
        const Sampling& smp = as_object<Sampling>(s, "sampling");
        const std::vector<Target> targets = as_object_list<Target>(t, "targets");
        const CrbOptions options = as_object<CrbOptions>(o, "options");  // a copy: the GIL is released
        py::gil_scoped_release nogil;
        return crb(ula, smp, targets, options);
      },
      py::arg("ula"), py::arg("sampling"), py::arg("targets"), py::arg("options"),
      "exact deterministic CRB (Slepian-Bangs, paper Sec. 4)");
}
