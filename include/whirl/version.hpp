#pragma once
/// \file version.hpp
/// The whirl version, from CMake's `project(whirl VERSION ...)`.

namespace whirl {

/// "MAJOR.MINOR.PATCH" of this build of the library.
[[nodiscard]] const char* version() noexcept;

}  // namespace whirl
