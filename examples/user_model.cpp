// A user model written as data: a single-DOF oscillator pressed onto a moving
// belt is not in the class, but two DOFs coupled by friction are. The TOML below
// is the two-DOF mode-coupling model with a different coupling stiffness.
#include <iostream>

#include "whirl/eigen.hpp"
#include "whirl/hopf.hpp"

int main() {
  const whirl::Model model = whirl::Model::from_string(R"(
dofs = [
  { name = "x1", inertia = "m", description = "mass 1" },
  { name = "x2", inertia = "m", description = "mass 2" },
]
[parameters]
mu = { value = 0.5, unit = "-", description = "friction coefficient" }
m  = { value = 1.0, unit = "kg", description = "masses" }
kc = { value = 0.4, unit = "N/m", description = "friction coupling" }
[[block]]
dofs = ["x1", "x2"]
stiffness = [[1.0, "-mu * kc"], ["kc", 1.5]]
damping = [[0.05, 0.0], [0.0, 0.05]]
[[polynomial_spring]]
dofs = ["x1"]
law = [0.0, 0.0, 0.5]
)", "example");
  std::cout << whirl::analyse_stability(model).report() << whirl::find_hopf(model).report();
  return 0;
}
