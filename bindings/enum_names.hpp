// The Python names of the enums that results carry, one table each: bind_options registers the enums with
// them and Result._fields (bind_estimator.cpp) returns them as plain strings.
#pragma once

#include "dsrsic/options.hpp"
#include "dsrsic/result.hpp"

namespace dsrsic_bindings {

inline const char* enum_name(dsrsic::RefineStatus s) {
  switch (s) {
    case dsrsic::RefineStatus::NotRefined: return "not_refined";
    case dsrsic::RefineStatus::Converged: return "converged";
    case dsrsic::RefineStatus::MaxIterationsReached: return "max_iterations";
  }
  return "unknown";
}

inline const char* enum_name(dsrsic::Profile p) {
  switch (p) {
    case dsrsic::Profile::Engineered: return "engineered";
    case dsrsic::Profile::Paper: return "paper";
  }
  return "unknown";
}

}  // namespace dsrsic_bindings
