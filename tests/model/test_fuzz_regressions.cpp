// Every input under fuzz/regressions/ (one per crash or hang class the fuzzer and the hand-made
// bad inputs found: nesting that overflowed the parser's stack, values whose stiffness over
// inertia overflows, inf/nan from expressions, misspelt keys) goes through the fuzz target's
// own function and ends in a clean error naming the problem, in the normal test suite.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../../fuzz/read_model.hpp"

namespace {

TEST(FuzzRegressions, EveryInputEndsInACleanError) {
  int inputs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(WHIRL_FUZZ_REGRESSIONS_DIR)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    const std::string error = whirl::fuzz::read_model(bytes.str());
    EXPECT_FALSE(error.empty()) << entry.path() << " was accepted";
    EXPECT_NE(error.find("fuzz.toml"), std::string::npos) << entry.path() << ": " << error.substr(0, 300);
    EXPECT_LT(error.size(), 400u) << entry.path() << ": the message is one readable line";
    ++inputs;
  }
  EXPECT_GE(inputs, 10);
}

}  // namespace
