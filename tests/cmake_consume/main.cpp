// Smoke test for the installed package: include the umbrella header, build a
// uniform linear array, print its size.  Exit code is the test verdict.
#include <dsrsic/dsrsic.hpp>

#include <iostream>

int main() {
  dsrsic::Ula ula(16, 0.1, 0.2);
  std::cout << "dsrsic consumer: ula.n_sensors = " << ula.n_sensors << '\n';
  return ula.n_sensors == 16 ? 0 : 1;
}
