// Whole-file reads and writes shared by every test folder (tests/*/): the tests compare files
// a run or a tool wrote with what they expect.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace areq::test {

// The bytes of the file at `path`; empty when it cannot be opened.
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Replaces the file at `path` with `text`.
inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

}  // namespace areq::test
