#pragma once
// One library call from Python: the GIL is released while the library computes,
// the library's progress callbacks forward to the user's Python `progress`
// callable (with the GIL re-acquired) and check for Ctrl-C (PyErr_CheckSignals),
// and a Python exception raised in either place unwinds the computation and is
// raised by the command.
//
// Unwinding uses `Interrupted`, which deliberately does not derive from
// std::exception: the library catches std::exception in places (a failed map
// point, a failed report stage) and would record an interruption as a numerical
// failure and go on. Every library object is RAII, so unwinding is clean.
//
// Only a callback on the thread that started the call unwinds. The library also
// calls progress callbacks from its own worker threads (the stability map's rows,
// the report's background simulation), where an exception would end the process
// (std::terminate); there the error is recorded, later callbacks return at once,
// and the error is raised when the call returns. PyErr_CheckSignals only sees a
// signal on Python's main thread anyway.

#include <pybind11/pybind11.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

namespace whirl::python {

namespace py = pybind11;

/// Thrown from a progress callback to unwind the library after a Python exception.
struct Interrupted {};

/// Which of the user's callables a library callback calls.
enum class Relay { Progress, Stage, None };

class Session {
 public:
  /// `progress`: None or a Python callable, called with the library's progress arguments;
  /// `stage`: None or a callable called with the text of each long stage (a sparse run's).
  explicit Session(py::object progress, py::object stage = py::none())
      : progress_(std::move(progress)), stage_(std::move(stage)) {}
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// A library progress callback taking `Args`: calls the user's callable `to` with them
  /// (converted to Python; none for Relay::None), then checks for Ctrl-C.
  template <class... Args>
  auto callback(Relay to = Relay::Progress) {
    const py::object* user = to == Relay::Progress ? &progress_ : to == Relay::Stage ? &stage_ : nullptr;
    return [this, user](Args... args) {
      const bool owner = std::this_thread::get_id() == owner_;
      if (stop_.load()) {
        if (owner) throw Interrupted{};
        return;
      }
      py::gil_scoped_acquire gil;
      try {
        if (user && !user->is_none()) (*user)(args...);
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      } catch (py::error_already_set& e) {
        remember(std::move(e));
        if (owner) throw Interrupted{};
      }
    };
  }

  /// Run `compute` (pure C++, no Python objects) with the GIL released; raise the
  /// Python exception a callback met, if any, once it has returned or unwound.
  template <class F>
  auto run(F&& compute) -> decltype(compute()) {
    owner_ = std::this_thread::get_id();
    std::optional<decltype(compute())> out;
    try {
      py::gil_scoped_release release;
      out.emplace(compute());
    } catch (const Interrupted&) {
    }
    if (error_) throw *error_;
    if (!out) throw std::logic_error("whirl: a computation was interrupted without a Python error");
    return std::move(*out);
  }

 private:
  void remember(py::error_already_set&& e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = std::make_unique<py::error_already_set>(std::move(e));
    stop_.store(true);
  }

  py::object progress_, stage_;
  std::thread::id owner_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::unique_ptr<py::error_already_set> error_;
};

}  // namespace whirl::python
