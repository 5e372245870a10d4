#pragma once
namespace dsrsic {
const char* version();  ///< library version string, e.g. "0.1.0"
}
