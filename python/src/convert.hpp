#pragma once
// Conversions between the library's values and Python objects that pybind11 does
// not do by itself: the JSON of a result as Python objects (to_dict), and numpy
// views of std::vector<double> members that share the result's memory.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <vector>

#include "whirl/json.hpp"

namespace whirl::python {

namespace py = pybind11;

/// The Python value of a JSON document, as json.loads would give for the text the
/// CLI prints: objects keep their key order (dict), numbers keep their exact double
/// (or int), and a non-finite double is None (nlohmann's dump writes null for it).
[[nodiscard]] py::object to_python(const Json& j);

/// A read-only 1-D numpy array over `values`, kept alive by `owner` (no copy).
[[nodiscard]] py::array view(const std::vector<double>& values, py::handle owner);

}  // namespace whirl::python
