// whirl's Python exceptions, in the classes of the CLI's exit codes.

#include <new>
#include <stdexcept>

#include "bindings.hpp"

namespace whirl::python {
namespace {

// Created once at import and kept for the life of the interpreter (never released:
// a static py::object would be destroyed after the interpreter has finalised).
PyObject* g_error = nullptr;
PyObject* g_not_found = nullptr;
PyObject* g_not_converged = nullptr;
PyObject* g_accuracy_warning = nullptr;

[[noreturn]] void raise(PyObject* type, const std::string& message, py::handle result) {
  py::object exc = py::reinterpret_borrow<py::object>(type)(message);
  exc.attr("result") = result ? py::reinterpret_borrow<py::object>(result) : py::none();
  PyErr_SetObject(type, exc.ptr());
  throw py::error_already_set();
}

}  // namespace

void raise_for_status(Status status, const std::string& message, py::handle result) {
  switch (status) {
    case Status::Converged: return;
    case Status::InvalidInput: raise(PyExc_ValueError, message, result);
    case Status::NotFound: raise(g_not_found, message, result);
    default: raise(g_not_converged, message, result);
  }
}

void warn_accuracy(const std::string& message) {
  if (PyErr_WarnEx(g_accuracy_warning, message.c_str(), 2) != 0) throw py::error_already_set();
}

void raise_library_exception() {
  try {
    throw;
  } catch (const py::error_already_set&) {
    throw;
  } catch (const ModelError& e) {
    throw py::value_error(e.what());
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  } catch (const std::bad_alloc&) {
    throw;  // pybind11 raises MemoryError
  } catch (const std::exception& e) {
    raise(g_not_converged, e.what(), py::handle());
  }
}

void bind_exceptions(py::module_& m) {
  g_error = PyErr_NewExceptionWithDoc("whirl.WhirlError",
                                      "Base class of whirl's numerical failures (a RuntimeError); `result` holds the "
                                      "result object when there is one (its to_dict() is the CLI's --json object).",
                                      PyExc_RuntimeError, nullptr);
  g_not_found = PyErr_NewExceptionWithDoc(
      "whirl.NotFoundError",
      "The requested object does not exist in the range asked for: no crossing, no cycle (the CLI's exit code 3).",
      g_error, nullptr);
  g_not_converged = PyErr_NewExceptionWithDoc(
      "whirl.NotConvergedError", "A solver stopped without meeting its tolerances (the CLI's exit code 4).", g_error,
      nullptr);
  g_accuracy_warning = PyErr_NewExceptionWithDoc(
      "whirl.AccuracyWarning",
      "A result that carries a warning on its accuracy or validity (what the CLI prints as 'warning:' on stderr): "
      "the reduced chain out of its depth, the discs separating on a cycle.",
      PyExc_UserWarning, nullptr);
  if (!g_error || !g_not_found || !g_not_converged || !g_accuracy_warning) throw py::error_already_set();
  m.add_object("AccuracyWarning", py::reinterpret_borrow<py::object>(g_accuracy_warning));
  m.add_object("WhirlError", py::reinterpret_borrow<py::object>(g_error));
  m.add_object("NotFoundError", py::reinterpret_borrow<py::object>(g_not_found));
  m.add_object("NotConvergedError", py::reinterpret_borrow<py::object>(g_not_converged));
  // Model files that cannot be used are invalid input, as for the CLI (exit code 2).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ModelError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace whirl::python
