// Umbrella header of the dsrsic library: dynamic DOA estimation by D-SR-SIC.
#pragma once

#include "dsrsic/atoms.hpp"
#include "dsrsic/beams.hpp"
#include "dsrsic/crb.hpp"
#include "dsrsic/estimator.hpp"
#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/options.hpp"
#include "dsrsic/reference_frame.hpp"
#include "dsrsic/result.hpp"
#include "dsrsic/simulate.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/version.hpp"
