// libFuzzer target: a sweep YAML file (sweep/sweep_spec.h, with its scales, figures and claims)
// and a sweep folder's sweep.json (sweep/sweep_store.h). Input: the YAML text, then after a NUL
// byte the JSON text. Bad input must end in a ConfigError (or another std::invalid_argument)
// with a message; anything else that escapes — another exception, a crash, a leak, a hang — is
// a bug.
#include <stdexcept>

#include "fuzz/fuzz_input.h"
#include "sweep/sweep_spec.h"
#include "sweep/sweep_store.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input = areq::fuzz::as_string(data, size);
  const size_t nul = input.find('\0');
  const std::string yaml = input.substr(0, nul);
  const std::string json = nul == std::string::npos ? "" : input.substr(nul + 1);
  const areq::fuzz::TempFile file("sweep", "yaml", yaml);
  try {
    (void)areq::load_sweep_file(file.path(), "");
  } catch (const std::invalid_argument&) {
  }
  try {
    const areq::SweepFile sweep = areq::parse_sweep_json(json, "sweep.json");
    // What is read back is written the same way again.
    const std::string text = areq::sweep_json_text(sweep);
    if (areq::sweep_json_text(areq::parse_sweep_json(text, "again")) != text) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
