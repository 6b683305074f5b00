// whirl._whirl: the compiled part of the Python package `whirl` (whirl/__init__.py
// adds the public command functions with their signatures and model_from_dict).

#include <chrono>

#include "bindings.hpp"
#include "whirl/heap.hpp"
#include "whirl/version.hpp"

namespace {

/// The baseline of bench/python_overhead.py: seconds per call of find_hopf(model)
/// with the default options in a C++ loop, with this module's own copy of the library
/// (the machine code whirl.hopf() runs).
double hopf_seconds(const whirl::Model& model, int calls) {
  pybind11::gil_scoped_release release;
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < calls; ++k) sink += whirl::find_hopf(model).critical_value;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!(sink > 0.0)) throw std::runtime_error("no Hopf point in the default range");
  return s / calls;
}

}  // namespace

PYBIND11_MODULE(_whirl, m) {
  namespace wp = whirl::python;
  m.doc() = "whirl's C++ library bound with pybind11 (use the package `whirl`, not this module).";
  m.attr("__version__") = whirl::version();
  whirl::keep_large_blocks_in_heap();  // the sparse LUs' memory reused, as in the CLI
  wp::bind_exceptions(m);
  wp::bind_model(m);
  wp::bind_results(m);
  wp::bind_commands(m);
  m.def("_hopf_seconds", &hopf_seconds, pybind11::arg("model"), pybind11::arg("calls"),
        "For bench/python_overhead.py: seconds per call of the library's find_hopf(model) in a C++ loop.");
}
