// Estimator: validate and convert the array with the GIL held, release it around the C++ call.
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <string>

#include "array_policy.hpp"
#include "enum_names.hpp"
#include "dsrsic/beams.hpp"
#include "dsrsic/estimator.hpp"

namespace py = pybind11;
using namespace dsrsic;
using dsrsic_bindings::CArray;

namespace {

// Zero-copy time-major input: the outer stride [elements] of x when its memory already is a time-major
// (sensors x snapshots) view of complex<T> -- the sensors of a sample adjacent, samples `outer` >= M
// elements apart, as a SigMF / SDR buffer or a Fortran-order array stores them (e.g. X.T of a (K, C) file
// map, or its first M channels) -- and 0 otherwise. `rows` x `cols` is the (M, n) matrix; `inner` and
// `step` the byte strides of x along them. A C-contiguous X is never taken here (the row-major path reads
// it in place too); anything else is copied to C order by to_c_array.
template <class T>
py::ssize_t time_major_outer(const py::array& x, py::ssize_t rows, py::ssize_t cols, py::ssize_t inner,
                             py::ssize_t step) {
  constexpr py::ssize_t item = sizeof(std::complex<T>);
  if (!py::isinstance<py::array_t<std::complex<T>>>(x)) return 0;  // exactly complex<T>, native byte order
  if (rows < 1 || cols < 1 || (x.flags() & py::array::c_style)) return 0;
  if (reinterpret_cast<std::uintptr_t>(x.data()) % alignof(std::complex<T>) != 0) return 0;
  if (rows > 1 && inner != item) return 0;
  if (step <= 0 || step % item != 0 || step / item < rows) return 0;
  return step / item;
}

template <class T>
using TimeMajorMap = Eigen::Map<const Eigen::Matrix<std::complex<T>, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>,
                                0, Eigen::OuterStride<>>;

template <class T>
Result estimate_typed(const Estimator& est, const py::array& x, std::optional<int> n_targets) {
  if (const py::ssize_t outer = time_major_outer<T>(x, x.shape(0), x.shape(1), x.strides(0), x.strides(1))) {
    const TimeMajorMap<T> view(static_cast<const std::complex<T>*>(x.data()), x.shape(0), x.shape(1),
                               Eigen::OuterStride<>(outer));
    py::gil_scoped_release release;
    return est.estimate_time_major(view, n_targets);
  }
  CArray<T> a = dsrsic_bindings::to_c_array<T>(x, "X");  // MemoryError with the size if the copy fails
  const Eigen::Map<const RowMatrix<std::complex<T>>> view(a.data(), a.shape(0), a.shape(1));
  py::gil_scoped_release release;
  return est.estimate(view, n_targets);
}

template <class T>
std::vector<Result> estimate_batch_typed(const Estimator& est, const py::array& x, std::optional<int> n_targets) {
  const int M = est.ula().n_sensors, K = est.sampling().n_snapshots;
  if (x.shape(1) != M || x.shape(2) != K) {
    throw py::value_error("X: expected shape (B, " + std::to_string(M) + ", " + std::to_string(K) +
                          ") (CPIs x sensors x snapshots), got (" + std::to_string(x.shape(0)) + ", " +
                          std::to_string(x.shape(1)) + ", " + std::to_string(x.shape(2)) + ")");
  }
  // (B, M, K) with CPI b starting K samples after CPI b - 1 (strides (K s, item, s)): one (M, B*K) view
  const py::ssize_t B = x.shape(0);
  if (B >= 1 && (B == 1 || x.strides(0) == K * x.strides(2))) {
    if (const py::ssize_t outer = time_major_outer<T>(x, M, B * K, x.strides(1), x.strides(2))) {
      const TimeMajorMap<T> view(static_cast<const std::complex<T>*>(x.data()), M, B * K,
                                 Eigen::OuterStride<>(outer));
      py::gil_scoped_release release;
      return est.estimate_batch_time_major(view, n_targets);
    }
  }
  CArray<T> a = dsrsic_bindings::to_c_array<T>(x, "X");  // MemoryError with the size if the copy fails
  const Eigen::Map<const RowMatrix<std::complex<T>>> view(a.data(), a.shape(0) * a.shape(1), a.shape(2));
  py::gil_scoped_release release;
  return est.estimate_batch(view, n_targets);
}

// Every field of a Result as plain Python values in one call (the facade's conversion to its dataclasses;
// attribute by attribute through the class bindings it cost ~50 us per target):
// (targets, fields) with targets a tuple of per-target tuples in TargetEstimate's field order and fields
// the Result's own, in the order of dsrsic_cpp._convert.
py::tuple result_fields(const Result& r) {
  using dsrsic_bindings::enum_name;
  py::tuple targets(r.targets.size());
  for (std::size_t i = 0; i < r.targets.size(); ++i) {
    const TargetEstimate& t = r.targets[i];
    const auto& g = t.grid_index;
    const auto& u = t.unobservable;
    targets[i] = py::make_tuple(
        t.theta0_deg, t.omega_e, t.v_r, t.a_r, t.amplitude, t.residual_energy, t.peak, t.detection_statistic,
        t.beam_theta_deg, py::make_tuple(g[0], g[1], g[2], g[3]), enum_name(t.refine_status), t.refine_iterations,
        py::make_tuple(t.crb.theta0_deg, t.crb.omega_e, t.crb.v_r, t.crb.a_r),
        py::make_tuple(u[0], u[1], u[2], u[3]));
  }
  const auto& s = r.searched_grid;
  return py::make_tuple(
      targets,
      py::make_tuple(enum_name(r.profile), r.decimation, r.search_decimation, py::make_tuple(s[0], s[1], s[2], s[3]),
                     r.map_updates, r.backfit_cycles, r.joint_clusters, r.input_energy, r.residual_energy,
                     r.noise_power, r.threshold, r.automatic_count, enum_name(r.status), enum_name(r.joint_status),
                     r.joint_iterations, r.joint_targets, r.reference_epoch, r.reference_element));
}

}  // namespace

void bind_estimator(py::module_& m) {
  // Beam sets of Eqs. 20-22 (dsrsic/beams.hpp); the facade validates the arguments.
  m.def("worst_beam_gain", &worst_beam_gain, py::arg("ula"), py::arg("theta"), py::arg("beams_deg"),
        py::call_guard<py::gil_scoped_release>());
  m.def(
      "auto_beams",
      [](const Ula& ula, const Grid& theta, double min_beam_gain) {
        BeamSet set = auto_beams(ula, theta, min_beam_gain);
        return py::make_tuple(set.angles_deg, set.worst_gain);
      },
      py::arg("ula"), py::arg("theta"), py::arg("min_beam_gain"));
  py::class_<TargetEstimate>(m, "TargetEstimate")
      .def_readonly("theta0_deg", &TargetEstimate::theta0_deg)
      .def_readonly("omega_e", &TargetEstimate::omega_e)
      .def_readonly("v_r", &TargetEstimate::v_r)
      .def_readonly("a_r", &TargetEstimate::a_r)
      .def_readonly("amplitude", &TargetEstimate::amplitude)
      .def_readonly("residual_energy", &TargetEstimate::residual_energy)
      .def_readonly("peak", &TargetEstimate::peak)
      .def_readonly("detection_statistic", &TargetEstimate::detection_statistic)
      .def_readonly("beam_theta_deg", &TargetEstimate::beam_theta_deg)
      .def_readonly("grid_index", &TargetEstimate::grid_index)
      .def_readonly("refine_status", &TargetEstimate::refine_status)
      .def_readonly("refine_iterations", &TargetEstimate::refine_iterations)
      .def_readonly("crb", &TargetEstimate::crb)
      .def_readonly("unobservable", &TargetEstimate::unobservable);
  py::class_<Result>(m, "Result")
      .def_readonly("targets", &Result::targets)
      .def_readonly("profile", &Result::profile)
      .def_readonly("decimation", &Result::decimation)
      .def_readonly("search_decimation", &Result::search_decimation)
      .def_readonly("searched_grid", &Result::searched_grid)
      .def_readonly("map_updates", &Result::map_updates)
      .def_readonly("backfit_cycles", &Result::backfit_cycles)
      .def_readonly("input_energy", &Result::input_energy)
      .def_readonly("residual_energy", &Result::residual_energy)
      .def_readonly("noise_power", &Result::noise_power)
      .def_readonly("threshold", &Result::threshold)
      .def_readonly("automatic_count", &Result::automatic_count)
      .def_readonly("joint_status", &Result::joint_status)
      .def_readonly("joint_iterations", &Result::joint_iterations)
      .def_readonly("joint_targets", &Result::joint_targets)
      .def_readonly("joint_clusters", &Result::joint_clusters)
      .def_readonly("status", &Result::status)
      .def_readonly("reference_epoch", &Result::reference_epoch)
      .def_readonly("reference_element", &Result::reference_element)
      .def("_fields", &result_fields);
  py::class_<Estimator>(m, "Estimator")
      .def(py::init<const Ula&, const Sampling&, const SearchGrid&, const Options&>(), py::arg("ula"),
           py::arg("sampling"), py::arg("grid"), py::arg("options"))
      .def(
          "estimate",
          [](const Estimator& est, const py::array& x, std::optional<int> n_targets) {
            dsrsic_bindings::check_numeric(x, "X", 2, "of shape (sensors, snapshots)");
            if (dsrsic_bindings::is_complex64(x)) return estimate_typed<float>(est, x, n_targets);
            return estimate_typed<double>(est, x, n_targets);
          },
          py::arg("X"), py::arg("n_targets"))
      .def(
          "estimate_batch",
          [](const Estimator& est, const py::array& x, std::optional<int> n_targets) {
            dsrsic_bindings::check_numeric(x, "X", 3, "of shape (CPIs, sensors, snapshots)");
            if (dsrsic_bindings::is_complex64(x)) return estimate_batch_typed<float>(est, x, n_targets);
            return estimate_batch_typed<double>(est, x, n_targets);
          },
          py::arg("X"), py::arg("n_targets"))
      .def_property_readonly("n_threads", &Estimator::n_threads)
      .def_property_readonly("decimation", &Estimator::decimation)
      .def_property_readonly("search_decimation", &Estimator::search_decimation)
      .def_property_readonly("search_loss_db", &Estimator::search_loss_db)
      .def_property_readonly("beam_angles_deg", &Estimator::beam_angles_deg)
      .def_property_readonly("beam_gain", &Estimator::beam_gain)
      .def_property_readonly("ula", &Estimator::ula)
      .def_property_readonly("sampling", &Estimator::sampling)
      .def_property_readonly("grid", &Estimator::grid)
      .def_property_readonly("options", &Estimator::options);
}
