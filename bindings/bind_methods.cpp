// Baselines (MUSIC, CBF, ESPRIT, Joint-OMP, Joint-SPICE): validate and convert X with the GIL held,
// release it around the C++ call, wrap the result. complex64 input is converted to complex128 (a copy).
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "array_policy.hpp"
#include "dsrsic/methods/cbf.hpp"
#include "dsrsic/methods/esprit.hpp"
#include "dsrsic/methods/joint_omp.hpp"
#include "dsrsic/methods/joint_spice.hpp"
#include "dsrsic/methods/music.hpp"

namespace py = pybind11;
using namespace dsrsic;
using dsrsic_bindings::CArray;

namespace {

using CView = Eigen::Map<const CMatrix>;

CArray<double> as_cpi(const py::array& x) {
  dsrsic_bindings::check_numeric(x, "X", 2, "of shape (sensors, snapshots)");
  CArray<double> a = CArray<double>::ensure(x);
  if (!a) throw py::type_error("X: cannot convert to a complex array");
  return a;
}

template <class Method>
MethodResult run(const Method& method, const py::array& x, int n_targets) {
  const CArray<double> a = as_cpi(x);
  const CView view(a.data(), a.shape(0), a.shape(1));
  py::gil_scoped_release release;
  return method.estimate(view, n_targets);
}

}  // namespace

void bind_methods(py::module_& m) {
  py::enum_<MethodStatus>(m, "MethodStatus")
      .value("not_iterative", MethodStatus::NotIterative)
      .value("converged", MethodStatus::Converged)
      .value("max_iterations", MethodStatus::MaxIterationsReached);
  py::class_<MethodTarget>(m, "MethodTarget")
      .def_readonly("theta0_deg", &MethodTarget::theta0_deg)
      .def_readonly("omega_e", &MethodTarget::omega_e)
      .def_readonly("v_r", &MethodTarget::v_r)
      .def_readonly("a_r", &MethodTarget::a_r)
      .def_readonly("amplitude", &MethodTarget::amplitude)
      .def_readonly("peak", &MethodTarget::peak)
      .def_readonly("residual_energy", &MethodTarget::residual_energy)
      .def_readonly("grid_index", &MethodTarget::grid_index);
  py::class_<MethodResult>(m, "MethodResult")
      .def_readonly("targets", &MethodResult::targets)
      .def_readonly("status", &MethodResult::status)
      .def_readonly("iterations", &MethodResult::iterations)
      .def_readonly("inner_iterations", &MethodResult::inner_iterations)
      .def_readonly("objective", &MethodResult::objective)
      .def_readonly("n_snapshots_used", &MethodResult::n_snapshots_used);

  py::class_<MusicOptions>(m, "MusicOptions", "MUSIC options; defaults are those of the C++ struct.")
      .def(py::init<>())
      .def_readwrite("sub_cpi", &MusicOptions::sub_cpi)
      .def_readwrite("decimation", &MusicOptions::decimation)
      .def_readwrite("peak_refinements", &MusicOptions::peak_refinements)
      .def_readwrite("n_threads", &MusicOptions::n_threads)
      .def("validate", &MusicOptions::validate);
  py::class_<CbfOptions>(m, "CbfOptions", "CBF options; defaults are those of the C++ struct.")
      .def(py::init<>())
      .def_readwrite("sub_cpi", &CbfOptions::sub_cpi)
      .def_readwrite("decimation", &CbfOptions::decimation)
      .def_readwrite("peak_refinements", &CbfOptions::peak_refinements)
      .def_readwrite("n_threads", &CbfOptions::n_threads)
      .def("validate", &CbfOptions::validate);
  py::class_<EspritOptions>(m, "EspritOptions", "ESPRIT options; defaults are those of the C++ struct.")
      .def(py::init<>())
      .def_readwrite("sub_cpi", &EspritOptions::sub_cpi)
      .def_readwrite("decimation", &EspritOptions::decimation)
      .def("validate", &EspritOptions::validate);
  py::class_<JointOmpOptions>(m, "JointOmpOptions", "Joint-OMP options; defaults are those of the C++ struct.")
      .def(py::init<>())
      .def_readwrite("decimation", &JointOmpOptions::decimation)
      .def_readwrite("n_threads", &JointOmpOptions::n_threads)
      .def("validate", &JointOmpOptions::validate);
  py::class_<JointSpiceOptions>(m, "JointSpiceOptions", "Joint-SPICE options; defaults are those of the C++ struct.")
      .def(py::init<>())
      .def_readwrite("decimation", &JointSpiceOptions::decimation)
      .def_readwrite("max_iterations", &JointSpiceOptions::max_iterations)
      .def_readwrite("tol", &JointSpiceOptions::tol)
      .def_readwrite("cg_tol", &JointSpiceOptions::cg_tol)
      .def_readwrite("max_cg_iterations", &JointSpiceOptions::max_cg_iterations)
      .def_readwrite("n_threads", &JointSpiceOptions::n_threads)
      .def("validate", &JointSpiceOptions::validate);

  py::class_<Music>(m, "Music")
      .def(py::init<const Ula&, const Sampling&, const Grid&, const MusicOptions&>(), py::arg("ula"),
           py::arg("sampling"), py::arg("theta_deg"), py::arg("options"))
      .def("estimate", &run<Music>, py::arg("X"), py::arg("n_targets"))
      .def(
          "spectrum",
          [](const Music& self, const py::array& x, int n_sources) {
            const CArray<double> a = as_cpi(x);
            const CView view(a.data(), a.shape(0), a.shape(1));
            py::gil_scoped_release release;
            const Spectrum s = self.spectrum(view, n_sources);
            return std::make_pair(s.theta_deg, s.values);
          },
          py::arg("X"), py::arg("n_sources"));
  py::class_<Cbf>(m, "Cbf")
      .def(py::init<const Ula&, const Sampling&, const Grid&, const CbfOptions&>(), py::arg("ula"),
           py::arg("sampling"), py::arg("theta_deg"), py::arg("options"))
      .def("estimate", &run<Cbf>, py::arg("X"), py::arg("n_targets"))
      .def(
          "spectrum",
          [](const Cbf& self, const py::array& x) {
            const CArray<double> a = as_cpi(x);
            const CView view(a.data(), a.shape(0), a.shape(1));
            py::gil_scoped_release release;
            const Spectrum s = self.spectrum(view);
            return std::make_pair(s.theta_deg, s.values);
          },
          py::arg("X"));
  py::class_<Esprit>(m, "Esprit")
      .def(py::init<const Ula&, const Sampling&, const EspritOptions&>(), py::arg("ula"), py::arg("sampling"),
           py::arg("options"))
      .def("estimate", &run<Esprit>, py::arg("X"), py::arg("n_targets"));
  py::class_<JointOmp>(m, "JointOmp")
      .def(py::init<const Ula&, const Sampling&, const SearchGrid&, const JointOmpOptions&>(), py::arg("ula"),
           py::arg("sampling"), py::arg("grid"), py::arg("options"))
      .def("estimate", &run<JointOmp>, py::arg("X"), py::arg("n_targets"))
      .def_property_readonly("n_atoms", [](const JointOmp& s) { return s.dictionary().n_atoms(); })
      .def_property_readonly("n_samples", [](const JointOmp& s) { return s.dictionary().n_samples(); });
  py::class_<JointSpice>(m, "JointSpice")
      .def(py::init<const Ula&, const Sampling&, const SearchGrid&, const JointSpiceOptions&>(), py::arg("ula"),
           py::arg("sampling"), py::arg("grid"), py::arg("options"))
      .def("estimate", &run<JointSpice>, py::arg("X"), py::arg("n_targets"))
      .def(
          "powers",
          [](const JointSpice& self, const py::array& x) {
            const CArray<double> a = as_cpi(x);
            const CView view(a.data(), a.shape(0), a.shape(1));
            py::gil_scoped_release release;
            MethodResult info;
            RVector p = self.powers(view, &info);
            return std::make_pair(p, info);
          },
          py::arg("X"))
      .def_property_readonly("n_atoms", [](const JointSpice& s) { return s.dictionary().n_atoms(); })
      .def_property_readonly("n_samples", [](const JointSpice& s) { return s.dictionary().n_samples(); });
}
