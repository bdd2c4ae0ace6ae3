// libFuzzer target: a checkpoint folder's metadata — trainer_state.json (run/trainer_state.h)
// and the run's config.yaml (config/run_config.h load_resolved_config). Input: the JSON text,
// then after a NUL byte the YAML text. Bad input must end in a ConfigError (or another
// std::invalid_argument) with a message; anything else is a bug. A state that parses must
// survive its own round trip.
#include <cstdlib>
#include <stdexcept>

#include "common/errors.h"
#include "config/run_config.h"
#include "fuzz/fuzz_input.h"
#include "run/trainer_state.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input = areq::fuzz::as_string(data, size);
  const size_t nul = input.find('\0');
  const std::string json = input.substr(0, nul);
  try {
    const areq::TrainerState state = areq::TrainerState::parse(json, "trainer_state.json");
    const std::string again = state.to_json().dump();
    if (areq::TrainerState::parse(again, "round trip").to_json().dump() != again) std::abort();
  } catch (const std::invalid_argument&) {
  }
  if (nul == std::string::npos) return 0;
  const areq::fuzz::TempFile file("config", "yaml", input.substr(nul + 1));
  try {
    (void)areq::run_config_to_yaml(areq::load_resolved_config(file.path()));
  } catch (const std::invalid_argument&) {
  } catch (const areq::IoError&) {
  }
  return 0;
}
