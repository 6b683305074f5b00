#include "whirl/version.hpp"

namespace whirl {

const char* version() noexcept { return WHIRL_VERSION; }

}  // namespace whirl
