#include "dsrsic/version.hpp"

#ifndef DSRSIC_VERSION_STRING
#error "DSRSIC_VERSION_STRING must be defined by the build (CMakeLists.txt)"
#endif

namespace dsrsic {
const char* version() { return DSRSIC_VERSION_STRING; }
}  // namespace dsrsic
