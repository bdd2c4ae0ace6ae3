// Reading run folders for the learning curves (see run_metrics.h).
#include "viz/run_metrics.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "env/strings.h"

namespace areq {

namespace fs = std::filesystem;

size_t RunMetrics::column(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw std::invalid_argument(path + ": no column '" + name +
                              "'; the columns are: " + join(columns));
}

bool RunMetrics::has_column(const std::string& name) const {
  for (const std::string& c : columns)
    if (c == name) return true;
  return false;
}

std::string run_preset(const std::string& dir) {
  const fs::path config = fs::path(dir) / "config.yaml";
  if (fs::exists(config)) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(config.string());
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(config.string() + ": not valid YAML: " + e.what());
    }
    const YAML::Node name = root["name"];
    if (!name || !name.IsScalar() || name.as<std::string>().empty())
      throw std::invalid_argument(config.string() +
                                  ": has no 'name' key (the preset name), expected e.g. "
                                  "'name: areq'");
    return name.as<std::string>();
  }
  return run_name_without_seed(dir);
}

std::string run_name_without_seed(const std::string& dir) {
  std::string folder = fs::path(dir).lexically_normal().filename().string();
  if (folder.empty()) folder = fs::path(dir).lexically_normal().parent_path().filename().string();
  const size_t cut = folder.find("__seed");
  return cut == std::string::npos ? folder : folder.substr(0, cut);
}

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

}  // namespace

RunMetrics read_run(const std::string& dir, const std::string& file) {
  if (!fs::is_directory(dir))
    throw std::invalid_argument("run folder '" + dir + "' does not exist or is not a folder");
  const std::string path = (fs::path(dir) / file).string();
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::invalid_argument("cannot open '" + path + "' (expected a run folder with " + file +
                                " in it)");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  RunMetrics run;
  run.dir = dir;
  run.path = path;
  run.preset = run_preset(dir);
  size_t pos = 0;
  int line_no = 0;
  size_t t_col = 0;
  while (pos < text.size()) {
    const size_t end = text.find('\n', pos);
    if (end == std::string::npos && line_no > 0) break;  // a row still being written
    const std::string line = trim(text.substr(pos, end == std::string::npos ? end : end - pos));
    pos = end == std::string::npos ? text.size() : end + 1;
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    if (line.empty()) continue;
    std::vector<std::string> fields = split(line);
    for (auto& f : fields) f = trim(f);
    if (run.columns.empty()) {
      run.columns = fields;
      bool has_t = false;
      for (size_t i = 0; i < fields.size(); ++i)
        if (fields[i] == "t_env") t_col = i, has_t = true;
      if (!has_t)
        throw std::invalid_argument(
            where + ": the header has no 't_env' column (got: " + join(fields) + ")");
      continue;
    }
    if (fields.size() != run.columns.size())
      throw std::invalid_argument(where + ": " + std::to_string(fields.size()) +
                                  " fields, expected " + std::to_string(run.columns.size()) +
                                  " as in the header");
    std::vector<double> row;
    for (size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].empty()) {
        row.push_back(std::nan(""));
        continue;
      }
      char* stop = nullptr;
      errno = 0;
      const double v = std::strtod(fields[i].c_str(), &stop);
      if (*stop != '\0' || errno == ERANGE || !std::isfinite(v))
        throw std::invalid_argument(where + ": " + run.columns[i] + " = '" + fields[i] +
                                    "' is not a finite number");
      row.push_back(v);
    }
    if (std::isnan(row[t_col])) throw std::invalid_argument(where + ": t_env is empty");
    // An env-step count: a whole number that a double holds exactly (callers cast it to int64).
    if (!(row[t_col] >= 0 && row[t_col] <= 9007199254740992.0 &&
          row[t_col] == std::floor(row[t_col])))
      throw std::invalid_argument(where + ": t_env = '" + fields[t_col] +
                                  "', expected a whole number in [0, 2^53]");
    if (!run.rows.empty() && !(row[t_col] > run.rows.back()[t_col]))
      throw std::invalid_argument(
          where + ": t_env " + fields[t_col] + " does not increase (the row before has " +
          std::to_string(static_cast<long long>(run.rows.back()[t_col])) + ")");
    run.rows.push_back(std::move(row));
    run.lines.push_back(line_no);
  }
  if (run.columns.empty()) throw std::invalid_argument(path + ": empty (expected a header row)");
  return run;
}

}  // namespace areq
