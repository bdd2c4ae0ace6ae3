// The sweep backends (DESIGN §9, docs/cluster.md): both start one `areq sweep task` per run, and
// the task starts or resumes `areq train`; the run folders are the only state.
//   local: a process pool on this machine (`--jobs` tasks at once); a failed attempt is tried
//          again until the task marks the run FAILED; SIGINT / SIGTERM / SIGHUP are passed to the
//          tasks (each run checkpoints and stops, resumable), no new task starts.
//   slurm: an sbatch job-array script (one task per run, `%` throttle, --requeue, a warning
//          signal before the time limit) and a dependent (afterany) job that runs `areq sweep
//          report`; submitted with sbatch.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace areq {

struct LocalOptions {
  std::string sweep_dir;
  std::vector<std::string> runs;  // run names, in start order
  std::string sweep_binary;       // runs `sweep task`
  std::string areq;               // runs `train`
  int jobs = 1;
  int64_t eval_episodes = 0;  // SweepFile::eval_episodes: a run is done once evaluated too
};

// Returns 0 when every run is done, 75 when a signal stopped the sweep (rerun to resume), 1 when
// some run failed for good or is run by another process.
int run_local(const LocalOptions& options, std::ostream& out);

struct SlurmOptions {
  std::string job_name;
  std::string partition;
  std::string time;  // --time (Slurm's formats, e.g. 24:00:00 or 2-00:00:00)
  std::string mem;   // --mem per task (e.g. 8G)
  std::string account;
  int cpus_per_task = 1;
  int max_running = 0;             // the array's % throttle (0: none)
  int warn_seconds = 300;          // --signal=B:USR1@warn_seconds
  std::vector<std::string> extra;  // more #SBATCH lines for the array (e.g. --qos=low)
};

// The job-array script: task i runs `sweep task SWEEP RUNS[i]`. Paths must be absolute.
std::string slurm_array_script(const SlurmOptions& options, const std::string& sweep_dir,
                               const std::vector<std::string>& runs,
                               const std::string& sweep_binary, const std::string& areq,
                               const std::string& workdir);
// The report job (submitted with --dependency=afterany:ARRAY_JOB).
std::string slurm_report_script(const SlurmOptions& options, const std::string& sweep_dir,
                                const std::string& sweep_binary, const std::string& workdir);

// The job id in `sbatch --parsable`'s output ("123" or "123;cluster"); throws naming the output.
std::string parse_sbatch_job_id(const std::string& output);

struct SlurmJobs {
  std::string array_job;  // "" when no run needed a task
  std::string report_job;
};

// Writes SWEEP/slurm/sweep.sbatch and report.sbatch, submits them with `sbatch` (the array,
// then the report job depending on it) and returns the job ids. Throws naming sbatch's output
// when a submission fails.
SlurmJobs submit_slurm(const SlurmOptions& options, const std::string& sweep_dir,
                       const std::vector<std::string>& runs, const std::string& sweep_binary,
                       const std::string& areq, const std::string& workdir,
                       const std::string& sbatch = "sbatch");

// Quotes a word for bash ('...' with embedded ' escaped) when it needs it.
std::string shell_quote(const std::string& word);

}  // namespace areq
