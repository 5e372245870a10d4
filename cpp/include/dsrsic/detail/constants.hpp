// Mathematical constants (portable: no M_PI).
#pragma once

namespace dsrsic::detail {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace dsrsic::detail
