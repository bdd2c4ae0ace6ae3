// libFuzzer target: the map-file parser (env/grid.h parse_map: MovingAI .map and plain text).
// Bad input must end in a std::invalid_argument with a message; anything else is a bug.
#include <stdexcept>

#include "env/grid.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const areq::Grid grid = areq::parse_map(areq::fuzz::as_string(data, size), "fuzz.map");
    (void)areq::largest_free_component(grid);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
