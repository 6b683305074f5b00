// libFuzzer target: the model reader and the expression parser on arbitrary bytes
// (scripts/fuzz.sh builds it with clang, -fsanitize=fuzzer,address,undefined).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "read_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)whirl::fuzz::read_model(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
