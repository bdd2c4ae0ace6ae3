// Run-folder markers and status classification (see run_folder.h; DESIGN §9).
#include "sweep/run_folder.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/json_integer.h"
#include "sweep/sweep_spec.h"
#include "viz/run_metrics.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

std::string first_line(const std::string& text) {
  const size_t nl = text.find('\n');
  return nl == std::string::npos ? text : text.substr(0, nl);
}

// The last non-empty test_success_rate of a metrics or eval_N.csv file (-1 when none).
double last_test_success(const RunMetrics& m) {
  if (m.rows.empty()) return -1;
  const size_t col = m.column("test_success_rate");
  for (auto row = m.rows.rbegin(); row != m.rows.rend(); ++row)
    if (!std::isnan((*row)[col])) return (*row)[col];
  return -1;
}

}  // namespace

double recent_env_steps_per_s(const RunMetrics& m, size_t span) {
  if (m.rows.size() < 2 || span == 0) return -1;
  if (!m.has_column("wall_time_s")) return -1;
  const size_t wall_col = m.column("wall_time_s");
  const size_t t_col = m.column("t_env");
  const std::vector<double>& last = m.rows.back();
  const std::vector<double>& first = m.rows[m.rows.size() - 1 - std::min(span, m.rows.size() - 1)];
  const double seconds = last[wall_col] - first[wall_col];
  if (!(seconds > 0)) return -1;  // also NaN
  return (last[t_col] - first[t_col]) / seconds;
}

const char* phase_name(RunPhase phase) {
  switch (phase) {
    case RunPhase::kDone:
      return "done";
    case RunPhase::kRunning:
      return "running";
    case RunPhase::kWaiting:
      return "waiting";
    case RunPhase::kFailed:
      return "failed";
  }
  return "?";
}

std::string last_line(const std::string& text) {
  size_t end = text.size();
  while (end > 0) {
    while (end > 0 && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
    if (end == 0) break;
    const size_t start = text.rfind('\n', end - 1);
    const size_t from = start == std::string::npos ? 0 : start + 1;
    return text.substr(from, end - from);
  }
  return "";
}

std::string short_hostname() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "localhost";
  std::string name(buf);
  const size_t dot = name.find('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

bool process_alive(int64_t pid) {
  if (pid <= 0) return false;
  return kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

bool run_complete(const std::string& run_dir, int64_t eval_episodes) {
  const fs::path dir(run_dir);
  return fs::exists(dir / kDoneMarker) &&
         (eval_episodes <= 0 || fs::exists(dir / eval_file_name(eval_episodes)));
}

int64_t newest_checkpoint(const std::string& run_dir) {
  int64_t newest = -1;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(run_dir) / "checkpoints", ec)) {
    const std::string name = entry.path().filename().string();
    // Checkpoint folders are named by their t_env: digits, at most 18 (int64 holds them all).
    if (name.empty() || name.size() > 18 ||
        name.find_first_not_of("0123456789") != std::string::npos)
      continue;
    if (!fs::exists(entry.path() / "trainer_state.json")) continue;
    newest = std::max<int64_t>(newest, std::stoll(name));
  }
  return newest;
}

bool read_running_marker(const std::string& run_dir, RunningMarker& out) {
  const fs::path path = fs::path(run_dir) / kRunningMarker;
  if (!fs::exists(path)) return false;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text_or_empty(path));
    out.host = j.at("host").get<std::string>();
    out.pid = json_integer<pid_t>(j.at("pid"), "pid", 1);  // kill(0 or -1, 0) is not a probe
    out.slurm_job = j.value("slurm_job", "");
    return true;
  } catch (const std::exception&) {
    return false;  // being written, or damaged: treated as no marker
  }
}

RunStatus classify_run(const std::string& run_dir, const std::string& this_host,
                       const std::function<bool(int64_t)>& pid_alive, int64_t eval_episodes) {
  RunStatus status;
  const fs::path dir(run_dir);
  status.checkpoint_t_env = newest_checkpoint(run_dir);
  if (fs::exists(dir / "metrics.csv")) {
    try {
      const RunMetrics m = read_run(run_dir);
      if (!m.rows.empty()) status.t_env = static_cast<int64_t>(m.rows.back()[m.column("t_env")]);
      status.test_success = last_test_success(m);
      status.env_steps_per_s = recent_env_steps_per_s(m);
    } catch (const std::exception& e) {
      status.detail = e.what();
    }
  }
  if (fs::exists(dir / kDoneMarker)) {
    if (run_complete(run_dir, eval_episodes)) {
      status.phase = RunPhase::kDone;
      if (eval_episodes > 0) {
        try {
          status.eval_success = last_test_success(read_run(run_dir, eval_file_name(eval_episodes)));
        } catch (const std::exception& e) {
          status.detail = e.what();
        }
      }
      return status;
    }
    status.detail = "trained; the " + std::to_string(eval_episodes) +
                    "-episode evaluation of its checkpoints is pending";
  }
  if (fs::exists(dir / kFailedMarker)) {
    status.phase = RunPhase::kFailed;
    const std::string text = read_text_or_empty((dir / kFailedMarker).string());
    status.detail = first_line(text);
    const size_t log = text.find("\nlog: ");
    if (log != std::string::npos) status.log = first_line(text.substr(log + 6));
    return status;
  }
  RunningMarker marker;
  if (read_running_marker(run_dir, marker)) {
    if (marker.host != this_host || pid_alive(marker.pid)) {
      status.phase = RunPhase::kRunning;
      status.where = "host " + marker.host + " pid " + std::to_string(marker.pid);
      if (!marker.slurm_job.empty()) status.where += ", slurm job " + marker.slurm_job;
      return status;
    }
    status.detail = "stale RUNNING marker (pid " + std::to_string(marker.pid) + " is gone)";
  }
  status.phase = RunPhase::kWaiting;
  return status;
}

std::string read_text_or_empty(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace areq
