// libFuzzer target: a scenario YAML file and `--set` overrides (config/scenario_loader.h).
// Input: the YAML text, then after a NUL byte one override "key=value" per line. Bad input must
// end in a ConfigError (or another std::invalid_argument) with a message; anything else that
// escapes — another exception, a crash, a leak, a hang — is a bug.
#include <stdexcept>

#include "common/errors.h"
#include "config/scenario_loader.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto [yaml, overrides] = areq::fuzz::split_at_nul(areq::fuzz::as_string(data, size));
  const areq::fuzz::TempFile file("scenario", "yaml", yaml);
  try {
    const areq::ScenarioConfig config = areq::load_scenario(file.path(), overrides);
    (void)areq::scenario_to_yaml(config);
  } catch (const std::invalid_argument&) {
  } catch (const areq::IoError&) {  // a map_file that cannot be read
  }
  return 0;
}
