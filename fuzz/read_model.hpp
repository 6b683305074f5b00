#pragma once
// One fuzz input through the model reader and the expression parser: parse the bytes as a
// model file and assemble it at its parameter values. Shared by the libFuzzer target
// (model_reader_fuzzer.cpp) and the regression test that replays fuzz/regressions/.

#include <stdexcept>
#include <string>
#include <string_view>

#include "whirl/model.hpp"

namespace whirl::fuzz {

/// "" when the input is a model that assembles, else the clean error (ModelError or
/// std::invalid_argument) it was rejected with. Any other exception, a crash or a hang
/// is a finding.
inline std::string read_model(std::string_view bytes) {
  try {
    const Model model = Model::from_string(std::string(bytes), "fuzz.toml");
    (void)model.assemble();
    return {};
  } catch (const std::exception& e) {
    if (!is_input_error(e)) throw;
    return e.what();
  }
}

}  // namespace whirl::fuzz
