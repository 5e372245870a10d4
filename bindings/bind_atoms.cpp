// Atoms (Eqs. 17, 25, 28), the seeded simulator and the automatic decimation factor. Arguments are converted
// by arg_policy.hpp (named TypeError/ValueError), the output size is checked against the machine's memory
// (array_policy.hpp) and the phase of every target over the CPI must be finite, all before the GIL is released.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <complex>
#include <string>

#include "arg_policy.hpp"
#include "array_policy.hpp"
#include "dsrsic/atoms.hpp"
#include "dsrsic/estimator.hpp"
#include "dsrsic/simulate.hpp"

namespace py = pybind11;
using namespace dsrsic;
using namespace dsrsic_bindings;

namespace {
constexpr std::size_t kComplexBytes = sizeof(std::complex<double>);

void check_target(const Ula& ula, const Sampling& s, double th, double w, double v, double a) {
  check_phase_finite(ula, s, Target(th, w, v, a), "");
}
}  // namespace

void bind_atoms(py::module_& m) {
  m.def(
      "time_atom",
      [](py::handle u, py::handle s, py::handle v, py::handle a) {
        const Ula& ula = as_object<Ula>(u, "ula");
        const Sampling& smp = as_object<Sampling>(s, "sampling");
        const double v_r = as_real(v, "v_r"), a_r = as_real(a, "a_r");
        check_target(ula, smp, 0.0, 0.0, v_r, a_r);
        check_allocation("time_atom", smp.n_snapshots, 1, kComplexBytes);
        py::gil_scoped_release nogil;
        return time_atom(ula, smp, v_r, a_r);
      },
      py::arg("ula"), py::arg("sampling"), py::arg("v_r"), py::arg("a_r"), "Eq. 25: the K time atom of (v_r, a_r)");
  m.def(
      "steering_atom",
      [](py::handle u, py::handle s, py::handle th, py::handle w) {
        const Ula& ula = as_object<Ula>(u, "ula");
        const Sampling& smp = as_object<Sampling>(s, "sampling");
        const double theta0_deg = as_real(th, "theta0_deg"), omega_e = as_real(w, "omega_e");
        check_target(ula, smp, theta0_deg, omega_e, 0.0, 0.0);
        check_allocation("steering_atom", ula.n_sensors, smp.n_snapshots, kComplexBytes);
        py::gil_scoped_release nogil;
        return steering_atom(ula, smp, theta0_deg, omega_e);
      },
      py::arg("ula"), py::arg("sampling"), py::arg("theta0_deg"), py::arg("omega_e"),
      "Eq. 28: the M x K steering atom of (theta0, omega_e)");
  m.def(
      "full_atom",
      [](py::handle u, py::handle s, py::handle th, py::handle w, py::handle v, py::handle a) {
        const Ula& ula = as_object<Ula>(u, "ula");
        const Sampling& smp = as_object<Sampling>(s, "sampling");
        const double theta0_deg = as_real(th, "theta0_deg"), omega_e = as_real(w, "omega_e");
        const double v_r = as_real(v, "v_r"), a_r = as_real(a, "a_r");
        check_target(ula, smp, theta0_deg, omega_e, v_r, a_r);
        check_allocation("full_atom", ula.n_sensors, smp.n_snapshots, kComplexBytes);
        py::gil_scoped_release nogil;
        return full_atom(ula, smp, theta0_deg, omega_e, v_r, a_r);
      },
      py::arg("ula"), py::arg("sampling"), py::arg("theta0_deg"), py::arg("omega_e"), py::arg("v_r"), py::arg("a_r"),
      "Eq. 17: the M x K atom of one target");
  m.def(
      "simulate",
      [](py::handle u, py::handle s, py::handle t, py::handle np_, py::handle sd, py::handle nt) {
        const Ula& ula = as_object<Ula>(u, "ula");
        const Sampling& smp = as_object<Sampling>(s, "sampling");
        const std::vector<Target> targets = as_object_list<Target>(t, "targets");
        const double noise_power = as_real(np_, "noise_power");
        const std::uint64_t seed = as_uint64(sd, "seed");
        const int n_threads = as_int32(nt, "n_threads", 0);
        for (std::size_t p = 0; p < targets.size(); ++p)
          check_phase_finite(ula, smp, targets[p], ("targets[" + std::to_string(p) + "]").c_str());
        check_allocation("simulate", ula.n_sensors, smp.n_snapshots, kComplexBytes);
        py::gil_scoped_release nogil;
        return simulate(ula, smp, targets, noise_power, seed, n_threads);
      },
      py::arg("ula"), py::arg("sampling"), py::arg("targets"), py::arg("noise_power"), py::arg("seed"),
      py::arg("n_threads") = 0, "seeded M x K data of the SPEC model (Eqs. 12, 14)");
  m.def(
      "decimation_factor",
      [](py::handle u, py::handle s, py::handle g, py::handle l) {
        return decimation_factor(as_object<Ula>(u, "ula"), as_object<Sampling>(s, "sampling"),
                                 as_object<SearchGrid>(g, "grid"), as_real(l, "max_loss_db"));
      },
      py::arg("ula"), py::arg("sampling"), py::arg("grid"), py::arg("max_loss_db"),
      "automatic decimation factor of the time search");
}
