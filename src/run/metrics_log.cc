// metrics.csv / metrics.jsonl (DESIGN §4-5).
#include "run/metrics_log.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "common/file_io.h"
#include "env/scenario.h"  // ConfigError

namespace areq {

namespace fs = std::filesystem;

const std::vector<std::string>& MetricsLog::default_columns() {
  static const std::vector<std::string> columns = {"t_env",
                                                   "episodes",
                                                   "updates",
                                                   "skipped_updates",
                                                   "epsilon",
                                                   "test_goals_found_mean",
                                                   "test_success_rate",
                                                   "test_return_mean",
                                                   "test_ep_length_mean",
                                                   "test_collisions_mean",
                                                   "goals_found_mean",
                                                   "success_rate",
                                                   "return_mean",
                                                   "ep_length_mean",
                                                   "collisions_mean",
                                                   "loss",
                                                   "td_error_abs",
                                                   "q_taken_mean",
                                                   "target_mean",
                                                   "grad_norm",
                                                   "steps_per_s",
                                                   "updates_per_s",
                                                   "wall_time_s",
                                                   "time_collect_s",
                                                   "time_env_s",
                                                   "time_update_s",
                                                   "time_eval_s"};
  return columns;
}

std::string format_metric_value(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

namespace {
// Rewrites `path` keeping the header and the lines whose t_env (first field / key) <= limit. A
// last line cut off by a kill mid-write is dropped; a damaged line before it is a ConfigError
// naming the file and the line.
void truncate_file(const fs::path& path, int64_t limit, bool csv) {
  if (!fs::exists(path)) return;
  std::vector<std::string> lines;
  {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) lines.push_back(line);
  }
  std::ostringstream kept;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    if (csv && i == 0) {
      kept << line << "\n";
      continue;
    }
    double t = 0;
    try {
      if (csv) {
        size_t used = 0;
        const std::string first = line.substr(0, line.find(','));
        t = std::stod(first, &used);
        if (used != first.size() || line.find(',') == std::string::npos)
          throw std::invalid_argument("not a row");
      } else {
        t = nlohmann::json::parse(line).at("t_env").get<double>();
      }
    } catch (const std::exception&) {
      if (i + 1 == lines.size()) {
        std::cerr << "areq train: note: " << path.string()
                  << ": dropping its last line, cut off when the run was stopped\n";
        break;
      }
      throw ConfigError(path.string() + ":" + std::to_string(i + 1) +
                        ": not a metrics row; the file is damaged (the rows before the "
                        "checkpoint are kept when it is repaired by hand)");
    }
    if (t <= static_cast<double>(limit)) kept << line << "\n";
  }
  write_file_atomically(path.string(), kept.str());
}

std::string header_line(const std::vector<std::string>& columns) {
  std::string line;
  for (size_t i = 0; i < columns.size(); ++i) line += (i ? "," : "") + columns[i];
  return line;
}

// A run resumed by a version with other columns: rewrite metrics.csv under the new header from
// the rows of metrics.jsonl (matched by name; a column a row lacks stays empty).
void rebuild_csv(const fs::path& csv, const fs::path& jsonl,
                 const std::vector<std::string>& columns) {
  std::ostringstream text;
  text << header_line(columns) << "\n";
  std::ifstream in(jsonl);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const nlohmann::json row = nlohmann::json::parse(line);
    for (size_t i = 0; i < columns.size(); ++i) {
      text << (i ? "," : "");
      if (row.contains(columns[i]) && row[columns[i]].is_number())
        text << format_metric_value(row[columns[i]].get<double>());
    }
    text << "\n";
  }
  write_file_atomically(csv.string(), text.str());
}
}  // namespace

MetricsLog::MetricsLog(const std::string& dir, std::vector<std::string> columns, int64_t keep_until)
    : dir_(dir), columns_(std::move(columns)) {
  const fs::path csv_path = fs::path(dir) / "metrics.csv";
  const fs::path jsonl_path = fs::path(dir) / "metrics.jsonl";
  if (keep_until >= 0) {
    truncate_file(csv_path, keep_until, true);
    truncate_file(jsonl_path, keep_until, false);
  }
  if (keep_until >= 0 && fs::exists(csv_path) && fs::exists(jsonl_path)) {
    std::ifstream in(csv_path);
    std::string header;
    std::getline(in, header);
    if (header != header_line(columns_)) rebuild_csv(csv_path, jsonl_path, columns_);
  }
  const bool has_header = fs::exists(csv_path) && fs::file_size(csv_path) > 0;
  csv_.open(csv_path, std::ios::app);
  jsonl_.open(jsonl_path, std::ios::app);
  if (!csv_ || !jsonl_) throw_io_error("cannot write metrics in", dir, errno ? errno : EACCES);
  if (!has_header) csv_ << header_line(columns_) << "\n" << std::flush;
}

void MetricsLog::write(const std::map<std::string, double>& row) {
  nlohmann::json j = nlohmann::json::object();
  for (size_t i = 0; i < columns_.size(); ++i) {
    const auto it = row.find(columns_[i]);
    csv_ << (i ? "," : "");
    if (it != row.end() && std::isfinite(it->second)) {
      csv_ << format_metric_value(it->second);
      j[columns_[i]] = it->second;
    }
  }
  csv_ << "\n" << std::flush;
  jsonl_ << j.dump() << "\n" << std::flush;
  if (!csv_ || !jsonl_) throw_io_error("cannot append a metrics row in", dir_, errno ? errno : EIO);
}

}  // namespace areq
