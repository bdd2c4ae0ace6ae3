// libFuzzer target: the episode-record reader (env/episode_record.h), one JSON line at a time
// and a whole .jsonl file. Bad input must end in a std::invalid_argument with a message;
// anything else is a bug. A record that parses must print and parse back to the same line.
#include <cstdlib>
#include <stdexcept>

#include "env/episode_record.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = areq::fuzz::as_string(data, size);
  try {
    const areq::EpisodeRecord record = areq::parse_json_line(text, "fuzz");
    const std::string line = areq::to_json_line(record);
    if (areq::to_json_line(areq::parse_json_line(line, "round trip")) != line) std::abort();
  } catch (const std::invalid_argument&) {
  }
  const areq::fuzz::TempFile file("record", "jsonl", text);
  try {
    (void)areq::load_records(file.path());
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
