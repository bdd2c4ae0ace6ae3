// One task of a sweep (DESIGN §9, docs/cluster.md "What a task does"): the same for the local
// backend and for each Slurm array task. It decides from the run folder alone what to do — skip
// a finished or failed run, resume from the newest complete checkpoint, or start from scratch —
// runs `areq train` with its output appended to the run's log, passes SIGTERM / SIGINT / SIGHUP /
// SIGUSR1 on to it once (train checkpoints and exits 75, "stopped, resumable"; a signal from
// Slurm's slurmstepd is not passed on, as it reaches train itself), and records the
// attempt: DONE on exit 0; FAILED at once on exit 3 (diverged), or when two failed attempts in a
// row end with the same exit code and last log line, or after kMaxFailedAttempts failures.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "sweep/sweep_spec.h"

namespace areq {

constexpr int kMaxFailedAttempts = 3;

// One finished attempt, a line of RUN/sweep_attempts.jsonl.
struct Attempt {
  std::string action;  // "start" or "resume"
  int exit_code = 0;
  std::string last_line;  // the last non-empty line the attempt wrote to the log
  double seconds = 0;
  std::string host;
  std::string slurm_job;
};

std::vector<Attempt> read_attempts(const std::string& run_dir);

// Whether the attempts (oldest first; the last one just ended with a failure: an exit code
// other than 0 and 75) make the run failed for good. Returns the reason ("" = retry): "diverged
// (exit 3)", "the same failure twice (exit N)", "N failed attempts".
std::string failure_verdict(const std::vector<Attempt>& attempts);

// `areq train` for the run: a fresh start (--config, --seed, --out, --scenario, every --set), or
// with `resume` a --resume of the folder with the run's resume-safe overrides (thread settings,
// device, plot_curves).
std::vector<std::string> train_command(const SweepRun& run, const std::string& run_dir,
                                       const std::string& areq, bool resume);

struct TaskOptions {
  std::string sweep_dir;
  SweepRun run;
  std::string areq;       // the binary that runs `train`
  std::string host;       // this machine (short_hostname())
  std::string slurm_job;  // "JOBID_TASKID" under Slurm, else ""
  // > 0: after train, `eval --all-checkpoints` on this many episodes into RUN/eval_N.csv; a
  // finished run without that file gets only the evaluation.
  int64_t eval_episodes = 0;
};

// Runs the task and prints one line per event on `out` ("done already: DIR", "start: DIR ...",
// "finished: DIR (N s)", "stopped: DIR ...", "failed: DIR ...", "FAILED: DIR ..."). Returns 0
// when the run is complete (or another live task runs it), the attempt's train exit code
// otherwise (75: stopped, resumable), and 1 for a run that was marked FAILED before.
int run_task(const TaskOptions& options, std::ostream& out);

// `areq eval --run RUN --episodes N --all-checkpoints --csv RUN/eval_N.csv`.
std::vector<std::string> eval_command(const std::string& run_dir, const std::string& areq,
                                      int64_t episodes);

}  // namespace areq
