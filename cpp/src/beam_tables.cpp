// Plan part: the Step-1 beams and their conjugate weights (Eq. 20; detail/beam_tables.hpp).
#include "dsrsic/detail/beam_tables.hpp"

#include <cmath>
#include <complex>

#include "dsrsic/beams.hpp"
#include "dsrsic/detail/constants.hpp"

namespace dsrsic::detail {

BeamTables::BeamTables(const Ula& ula, const Grid& theta, const Options& options) {
  // The broadside sum of Eq. 23 is the single beam at 0 deg; the automatic spacing is the rule of
  // Eqs. 21-22 (dsrsic/beams.hpp).
  if (options.auto_beam_spacing) {
    BeamSet set = auto_beams(ula, theta, options.min_beam_gain);
    beam_deg = std::move(set.angles_deg);
    beam_gain = set.worst_gain;
  } else {
    beam_deg = options.beam_spacing_deg ? spaced_beams(theta, *options.beam_spacing_deg) : std::vector<double>{0.0};
    beam_gain = worst_beam_gain(ula, theta, beam_deg);
  }
  const int M = ula.n_sensors;
  const double kd = ula.wavenumber() * ula.spacing;
  beam_conj.resize(static_cast<Eigen::Index>(beam_deg.size()), M);
  for (std::size_t b = 0; b < beam_deg.size(); ++b) {
    const double sb = std::sin(beam_deg[b] * kDegToRad);
    for (int m = 0; m < M; ++m) beam_conj(b, m) = std::polar(1.0 / M, kd * m * sb);
  }
}

}  // namespace dsrsic::detail
