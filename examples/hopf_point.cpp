// The Hopf point of the bundled brake at 15 bar, and its critical mode.
#include <iostream>

#include "whirl/hopf.hpp"

int main() {
  whirl::Model brake = whirl::load_model("brake-sinou2004");
  brake.set("P", 15e5);  // Pa; the piston force and everything derived from it follow
  const whirl::HopfResult hopf = whirl::find_hopf(brake);  // in mu, over [0.05, 1.5]
  std::cout << hopf.report();
  return hopf.ok() ? 0 : 1;
}
