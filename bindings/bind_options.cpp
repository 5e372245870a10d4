// Options (the single source of defaults) and the Search / JointRefine / RefineStatus enums.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "dsrsic/options.hpp"
#include "dsrsic/result.hpp"
#include "enum_names.hpp"

namespace py = pybind11;
using namespace dsrsic;

void bind_options(py::module_& m) {
  py::enum_<Search>(m, "Search")
      .value("decomposed", Search::Decomposed)
      .value("direct4d", Search::Direct4D);
  using dsrsic_bindings::enum_name;
  py::enum_<Profile>(m, "Profile")
      .value(enum_name(Profile::Engineered), Profile::Engineered)
      .value(enum_name(Profile::Paper), Profile::Paper);
  py::enum_<JointRefine>(m, "JointRefine")
      .value("off", JointRefine::Off)
      .value("auto", JointRefine::Auto)
      .value("on", JointRefine::On);
  py::enum_<RefineStatus>(m, "RefineStatus")
      .value(enum_name(RefineStatus::NotRefined), RefineStatus::NotRefined)
      .value(enum_name(RefineStatus::Converged), RefineStatus::Converged)
      .value(enum_name(RefineStatus::MaxIterationsReached), RefineStatus::MaxIterationsReached);
  py::class_<Options>(m, "Options", "Estimator options; defaults are those of the C++ struct.")
      .def(py::init<>())
      .def_readwrite("profile", &Options::profile)
      .def_readwrite("beam_spacing_deg", &Options::beam_spacing_deg)
      .def_readwrite("auto_beam_spacing", &Options::auto_beam_spacing)
      .def_readwrite("min_beam_gain", &Options::min_beam_gain)
      .def_readwrite("refine", &Options::refine)
      .def_readwrite("backfit_cycles", &Options::backfit_cycles)
      .def_readwrite("joint_refine", &Options::joint_refine)
      .def_readwrite("joint_cluster_cells", &Options::joint_cluster_cells)
      .def_readwrite("max_joint_iterations", &Options::max_joint_iterations)
      .def_readwrite("joint_step_tol", &Options::joint_step_tol)
      .def_readwrite("decimation", &Options::decimation)
      .def_readwrite("max_decimation_loss_db", &Options::max_decimation_loss_db)
      .def_readwrite("max_thinning_loss_db", &Options::max_thinning_loss_db)
      .def_readwrite("map_series", &Options::map_series)
      .def_readwrite("use_fft", &Options::use_fft)
      .def_readwrite("search_decimation", &Options::search_decimation)
      .def_readwrite("refine_compression", &Options::refine_compression)
      .def_readwrite("max_search_loss_db", &Options::max_search_loss_db)
      .def_readwrite("max_refine_iterations", &Options::max_refine_iterations)
      .def_readwrite("refine_step_tol", &Options::refine_step_tol)
      .def_readwrite("search", &Options::search)
      .def_readwrite("false_alarm", &Options::false_alarm)
      .def_readwrite("max_targets", &Options::max_targets)
      .def_readwrite("n_threads", &Options::n_threads)
      .def_readwrite("reference_epoch", &Options::reference_epoch)
      .def_readwrite("reference_element", &Options::reference_element)
      .def_readwrite("uncertainty", &Options::uncertainty)
      .def("validate", &Options::validate);
  m.def("paper_options", &paper_options, py::arg("base"),
        "base with the Paper profile's stage fields (Algorithm 1 exactly); the other fields are kept.");
}
