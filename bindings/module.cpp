// The private compiled module dsrsic_cpp._core. Each bind_*.cpp registers one component; no maths here.
#include <pybind11/pybind11.h>

#include "dsrsic/version.hpp"

namespace py = pybind11;

void bind_geometry(py::module_& m);
void bind_options(py::module_& m);
void bind_atoms(py::module_& m);
void bind_estimator(py::module_& m);
void bind_crb(py::module_& m);
void bind_methods(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "dsrsic compiled core (private: use the dsrsic_cpp package)";
  m.attr("__version__") = dsrsic::version();
  bind_geometry(m);
  bind_options(m);
  bind_atoms(m);
  bind_estimator(m);
  bind_crb(m);
  bind_methods(m);
}
