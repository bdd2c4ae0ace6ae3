// Helpers shared by the libFuzzer targets (DESIGN §8 "parsers of user files are fuzzed"): the
// input as a string, split into parts, and written to a per-process file for the parsers that
// read files (removed again when the input is done, so runs leave nothing in /tmp).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace areq::fuzz {

inline std::string as_string(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// The text before the first NUL byte, and the lines after it.
inline std::pair<std::string, std::vector<std::string>> split_at_nul(const std::string& input) {
  const size_t nul = input.find('\0');
  std::vector<std::string> lines;
  if (nul == std::string::npos) return {input, lines};
  std::string rest = input.substr(nul + 1), line;
  for (char c : rest) {
    if (c == '\n') {
      lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return {input.substr(0, nul), lines};
}

// `text` in /tmp/areq_fuzz_<tag>_<pid>.<ext> for as long as the object lives.
class TempFile {
 public:
  TempFile(const std::string& tag, const std::string& ext, const std::string& text)
      : path_("/tmp/areq_fuzz_" + tag + "_" + std::to_string(::getpid()) + "." + ext) {
    std::ofstream(path_, std::ios::binary | std::ios::trunc) << text;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace areq::fuzz
