// A sweep run's state, read from its run folder alone (DESIGN §9, docs/cluster.md "Watching"):
// the markers a sweep task writes beside what `areq train` writes, and the classification that
// `areq sweep status` prints, so that it works the same for every backend and on a login node.
//
//   RUN/DONE                   the run is complete: written by train as its last act
//   RUN/FAILED                 the run failed for good: exit code, last log line, log path
//   RUN/RUNNING                a task is running train in it: {"host", "pid", "slurm_job"}
//   RUN/sweep_attempts.jsonl   one line per finished attempt: start/resume, exit code, last line
//   RUN/checkpoints/T/trainer_state.json   the newest complete checkpoint (train)
//   RUN/metrics.csv            t_env and test_success_rate of the last evaluation (train)
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace areq {

inline const char* const kDoneMarker = "DONE";
inline const char* const kFailedMarker = "FAILED";
inline const char* const kRunningMarker = "RUNNING";
inline const char* const kAttemptsFile = "sweep_attempts.jsonl";

// `areq train`'s exit codes (DESIGN §8, docs/training.md).
constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitDiverged = 3;
constexpr int kExitIoError = 74;
constexpr int kExitStopped = 75;  // stopped by a signal after a checkpoint: resumable

enum class RunPhase { kDone, kRunning, kWaiting, kFailed };
const char* phase_name(RunPhase phase);  // "done", "running", "waiting", "failed"

struct RunStatus {
  RunPhase phase = RunPhase::kWaiting;
  int64_t t_env = -1;        // the last metrics.csv row's t_env (-1: no row)
  double test_success = -1;  // the last test_success_rate in metrics.csv (-1: none)
  double eval_success = -1;  // done, with eval_episodes > 0: eval_N.csv's last test_success_rate
  int64_t checkpoint_t_env = -1;  // the newest complete checkpoint (-1: none)
  double env_steps_per_s = -1;    // metrics.csv's recent training rate (-1: unknown)
  std::string where;              // running: "host H pid P" and the Slurm job when there is one
  std::string detail;             // failed: the FAILED marker's first line; else notes
  std::string log;                // failed: the log path the marker names
};

// What RUNNING holds.
struct RunningMarker {
  std::string host;
  int64_t pid = 0;
  std::string slurm_job;  // "JOBID_TASKID" under Slurm, else ""
};

// Classifies RUN_DIR. A RUNNING marker counts when its host is `this_host` and `pid_alive(pid)`,
// or when it names another host (which this machine cannot check); a marker of this host whose
// process is gone is stale (the run is waiting). A folder that does not exist is waiting.
// With eval_episodes > 0, a DONE run without its eval_N.csv is waiting ("evaluation pending"),
// and a done run's eval_success is the last row of that file (the final policy on N episodes).
RunStatus classify_run(const std::string& run_dir, const std::string& this_host,
                       const std::function<bool(int64_t)>& pid_alive, int64_t eval_episodes = 0);

// Whether a run needs nothing more: DONE, and with eval_episodes > 0 its eval_N.csv written
// (sweep_spec.h eval_file_name).
bool run_complete(const std::string& run_dir, int64_t eval_episodes);

struct RunMetrics;

// The training rate at the end of a metrics.csv: env steps per second of `wall_time_s` between
// the last row and the row `span` rows before it (or the first row). -1 when the file has no
// wall_time_s column, fewer than two rows, an empty wall time in either row, or no wall time
// between them. wall_time_s counts only time spent training (a resumed run goes on from its
// checkpoint's), so the rate does not include the pauses between attempts.
double recent_env_steps_per_s(const RunMetrics& m, size_t span = 10);

// The newest complete checkpoint's t_env (checkpoints/T/ with trainer_state.json), or -1.
int64_t newest_checkpoint(const std::string& run_dir);

// Reads RUN_DIR/RUNNING; false when the file is missing or not a marker.
bool read_running_marker(const std::string& run_dir, RunningMarker& out);

// The last non-empty line of `text` with trailing whitespace removed ("" when none).
std::string last_line(const std::string& text);
// The whole file, or "" when it cannot be opened (a marker or log that is not there yet).
std::string read_text_or_empty(const std::string& path);

// This machine's short host name (as `hostname -s`).
std::string short_hostname();

// kill(pid, 0) succeeds or fails with EPERM.
bool process_alive(int64_t pid);

}  // namespace areq
