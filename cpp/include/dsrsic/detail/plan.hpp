// Data-independent tables of an Estimator, built once by its constructor (docs/algorithm.md sections 1-3).
// The Plan is the union of cohesive parts, each read only by the stages that need it:
//   TimeAxis        the array and the working time axis (every stage)     detail/time_axis.hpp
//   BeamTables      the Step-1 beams (Step 1)                              detail/beam_tables.hpp
//   SteeringTables  theta0 / omega_e grid and steering phasors (Step 2)    detail/steering_tables.hpp
//   RadialTables    v_r / a_r grid, search stream, FFT, chirps (Step 1)    detail/radial_tables.hpp
// plus the grid, the options and the refinement box.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/options.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/detail/beam_tables.hpp"
#include "dsrsic/detail/radial_tables.hpp"
#include "dsrsic/detail/steering_tables.hpp"
#include "dsrsic/detail/time_axis.hpp"

namespace dsrsic::detail {

/// Real Dirichlet gain G_D(f) = sin(pi f D / fs) / (D sin(pi f / fs)) of a D-sample block sum for a tone of
/// frequency f [Hz] (docs/algorithm.md section 2); 1 for D = 1 and at multiples of fs.
double dirichlet_gain(double f, int D, double fs);

struct Plan : TimeAxis, BeamTables, SteeringTables, RadialTables {
  SearchGrid grid;
  Options options;
  Params lower{}, upper{};  // refinement box
  // The compressed refinement's time axis (block centres, decimation D D_c) for the default block length
  // D_c = compression_block(Options::refine_compression), built once; null when the compression is off.
  int compressed_block = 1;
  std::shared_ptr<const TimeAxis> compressed_axis;

  Plan(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, const Options& options);

  /// Params of the coarse grid point (i_theta, i_omega, i_v, i_a).
  Params grid_params(const std::array<int, 4>& index) const;
};

}  // namespace dsrsic::detail
