// The local and Slurm sweep backends (see backends.h; DESIGN §9).
#include "sweep/backends.h"
#include "common/file_io.h"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sweep/run_folder.h"
#include "sweep/sweep_store.h"
#include "viz/subprocess.h"

extern char** environ;

namespace areq {

namespace fs = std::filesystem;

namespace {

// The local pool's running tasks, for the signal handler (at most kMaxJobs at once).
constexpr int kMaxJobs = 1024;
volatile sig_atomic_t g_stop_signal = 0;
pid_t g_tasks[kMaxJobs];
volatile sig_atomic_t g_task_count = 0;

void stop_sweep(int sig) {
  g_stop_signal = sig;
  for (int i = 0; i < g_task_count; ++i)
    if (g_tasks[i] > 0) kill(g_tasks[i], sig);
}

const int kStopSignals[] = {SIGTERM, SIGINT, SIGHUP};

// Starts argv in a process group of its own: a terminal's Ctrl-C reaches the pool, which passes
// it on once.
pid_t spawn_task(const std::vector<std::string>& argv) {
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0].c_str(), nullptr, &attr, args.data(), environ);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) throw std::runtime_error("cannot run '" + argv[0] + "': " + std::strerror(rc));
  return pid;
}

// Values written into the scripts' `#SBATCH` and comment lines, where no quoting applies: a
// newline (or another control character) in one would end the line and start a shell command.
void require_script_lines(const SlurmOptions& o, const std::vector<std::string>& paths) {
  auto check = [](const std::string& value, const std::string& what) {
    for (char c : value)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
        throw std::invalid_argument(what + " '" + value.substr(0, 60) +
                                    "' holds a control character (a newline?): expected one "
                                    "line of printable text");
  };
  check(o.job_name, "the job name");
  check(o.partition, "--partition");
  check(o.time, "--time");
  check(o.mem, "--mem");
  check(o.account, "--account");
  for (const std::string& e : o.extra) check(e, "--slurm-extra");
  for (const std::string& p : paths) check(p, "the path");
}

}  // namespace

std::string shell_quote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-+=./:,@%") == std::string::npos)
    return word;
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int run_local(const LocalOptions& opt, std::ostream& out) {
  if (opt.jobs < 1 || opt.jobs > kMaxJobs)
    throw std::invalid_argument("--jobs " + std::to_string(opt.jobs) +
                                " is invalid: expected 1 to " + std::to_string(kMaxJobs));
  struct sigaction sa {
  }, old[3];
  sa.sa_handler = stop_sweep;
  sigemptyset(&sa.sa_mask);
  for (int i = 0; i < 3; ++i) sigaction(kStopSignals[i], &sa, &old[i]);
  g_stop_signal = 0;
  g_task_count = 0;

  std::deque<std::string> queue(opt.runs.begin(), opt.runs.end());
  std::map<pid_t, std::string> running;
  int failed = 0, elsewhere = 0, stopped = 0;
  auto start_next = [&] {
    const std::string run = queue.front();
    queue.pop_front();
    const pid_t pid =
        spawn_task({opt.sweep_binary, "sweep", "task", opt.sweep_dir, run, "--areq", opt.areq});
    running[pid] = run;
    // The handler reads g_tasks: fill the slot before the count covers it.
    g_tasks[g_task_count] = pid;
    g_task_count = g_task_count + 1;
  };
  auto forget = [&](pid_t pid) {
    for (int i = 0; i < g_task_count; ++i)
      if (g_tasks[i] == pid) {
        g_tasks[i] = g_tasks[g_task_count - 1];
        g_task_count = g_task_count - 1;
        break;
      }
    running.erase(pid);
  };
  try {
    while (!running.empty() || (!queue.empty() && g_stop_signal == 0)) {
      while (g_stop_signal == 0 && !queue.empty() && static_cast<int>(running.size()) < opt.jobs)
        start_next();
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
      }
      if (!running.count(pid)) continue;
      const std::string run = running[pid];
      forget(pid);
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      const fs::path dir = run_dir_of(opt.sweep_dir, run);
      if (run_complete(dir.string(), opt.eval_episodes)) continue;
      if (fs::exists(dir / kFailedMarker)) {
        ++failed;
      } else if (code == kExitStopped || g_stop_signal != 0) {
        ++stopped;
      } else if (code == 0) {
        ++elsewhere;  // the task found another live task in the folder
      } else {
        queue.push_back(run);  // a failed attempt, not yet failed for good: again
      }
    }
  } catch (...) {
    for (int i = 0; i < 3; ++i) sigaction(kStopSignals[i], &old[i], nullptr);
    throw;
  }
  for (int i = 0; i < 3; ++i) sigaction(kStopSignals[i], &old[i], nullptr);
  if (g_stop_signal != 0 || stopped > 0) {
    out << "sweep: stopped by signal " << static_cast<int>(g_stop_signal) << " (" << stopped
        << " runs checkpointed, " << queue.size()
        << " not started); run the same command again to resume" << std::endl;
    return kExitStopped;
  }
  if (failed > 0 || elsewhere > 0) {
    out << "sweep: " << failed << " runs failed (see `areq sweep status " << opt.sweep_dir << "`), "
        << elsewhere << " run by another process" << std::endl;
    return 1;
  }
  out << "sweep: every run started here finished (" << opt.sweep_dir << ")" << std::endl;
  return 0;
}

std::string slurm_array_script(const SlurmOptions& o, const std::string& sweep_dir,
                               const std::vector<std::string>& runs,
                               const std::string& sweep_binary, const std::string& areq,
                               const std::string& workdir) {
  if (runs.empty()) throw std::invalid_argument("slurm_array_script: no runs");
  require_script_lines(o, {sweep_dir, workdir});
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# areq sweep " << o.job_name << ": " << runs.size()
    << " runs, one job-array task each (docs/cluster.md). Each task starts its run or resumes\n"
    << "# it from its newest checkpoint (`areq sweep task`); warned before the time limit, it\n"
    << "# checkpoints and requeues itself. The run folders under the sweep folder are the state.\n"
    << "#SBATCH --job-name=" << o.job_name << "\n"
    << "#SBATCH --array=0-" << runs.size() - 1
    << (o.max_running > 0 ? "%" + std::to_string(o.max_running) : "") << "\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --signal=B:USR1@" << o.warn_seconds << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --output=" << sweep_dir << "/slurm/%A_%a.out\n"
    << "#SBATCH --chdir=" << workdir << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  if (!o.mem.empty()) s << "#SBATCH --mem=" << o.mem << "\n";
  if (!o.account.empty()) s << "#SBATCH --account=" << o.account << "\n";
  for (const std::string& e : o.extra) s << "#SBATCH " << e << "\n";
  s << "set -u\n"
    << "sweep=" << shell_quote(sweep_dir) << "\n"
    << "areq_sweep=" << shell_quote(sweep_binary) << "\n"
    << "areq_train=" << shell_quote(areq) << "\n"
    << "runs=(\n";
  for (size_t i = 0; i < runs.size(); ++i)
    s << "  " << shell_quote(runs[i]) << "  # task " << i << "\n";
  s << ")\n"
    << "run=\"${runs[$SLURM_ARRAY_TASK_ID]}\"\n"
    << "task=\"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\"\n"
    << "echo \"task $task: run $run on $(hostname -s), restart ${SLURM_RESTART_COUNT:-0}, "
       "$(date '+%F %T')\"\n"
    << "# The warning before the time limit (--signal=B:USR1) reaches this shell only: pass it\n"
    << "# on; the task passes it to train, which checkpoints and exits 75.\n"
    << "warned=0 child=\"\"\n"
    << "trap 'warned=1; [ -n \"$child\" ] && kill -USR1 \"$child\"' USR1\n"
    << "\"$areq_sweep\" sweep task \"$sweep\" \"$run\" --areq \"$areq_train\" &\n"
    << "child=$!\n"
    << "[ \"$warned\" = 1 ] && kill -USR1 \"$child\"\n"
    << "while kill -0 \"$child\" 2>/dev/null; do wait \"$child\"; done  # a trap ends a wait "
       "early\n"
    << "wait \"$child\"\n"
    << "rc=$?\n"
    << "requeue() {\n"
    << "  echo \"task $task: requeued ($1)\"\n"
    << "  scontrol requeue \"$task\"\n"
    << "}\n"
    << "case \"$rc\" in\n"
    << "  0) ;;\n"
    << "  75) [ \"$warned\" = 1 ] && requeue \"stopped at the time-limit warning, resumes\" ;;\n"
    << "  *) [ -e \"$sweep/$run/FAILED\" ] || requeue \"attempt failed with exit $rc, tried "
       "again\" ;;\n"
    << "esac\n"
    << "exit \"$rc\"\n";
  return s.str();
}

std::string slurm_report_script(const SlurmOptions& o, const std::string& sweep_dir,
                                const std::string& sweep_binary, const std::string& workdir) {
  require_script_lines(o, {sweep_dir, workdir});
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# areq sweep " << o.job_name
    << ": the figures, summary.md and claims.md of the finished runs (`areq sweep report`),\n"
    << "# submitted with --dependency=afterany:<the array job> so that it runs when every task "
       "has ended.\n"
    << "#SBATCH --job-name=" << o.job_name << "-report\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --output=" << sweep_dir << "/slurm/report_%j.out\n"
    << "#SBATCH --chdir=" << workdir << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=00:30:00\n";
  if (!o.account.empty()) s << "#SBATCH --account=" << o.account << "\n";
  s << "exec " << shell_quote(sweep_binary) << " sweep report " << shell_quote(sweep_dir) << "\n";
  return s.str();
}

std::string parse_sbatch_job_id(const std::string& output) {
  std::string id = output.substr(0, output.find_first_of(";\n"));
  while (!id.empty() && std::isspace(static_cast<unsigned char>(id.back()))) id.pop_back();
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("sbatch did not print a job id: '" + output + "'");
  return id;
}

SlurmJobs submit_slurm(const SlurmOptions& o, const std::string& sweep_dir,
                       const std::vector<std::string>& runs, const std::string& sweep_binary,
                       const std::string& areq, const std::string& workdir,
                       const std::string& sbatch) {
  const fs::path slurm_dir = fs::path(sweep_dir) / "slurm";
  fs::create_directories(slurm_dir);
  SlurmJobs jobs;
  auto submit = [&](std::vector<std::string> argv) {
    argv.insert(argv.begin(), {sbatch, "--parsable"});
    const ProcessResult r = run_process(argv);
    if (r.exit_code != 0)
      throw std::runtime_error("sbatch failed (exit " + std::to_string(r.exit_code) +
                               "): " + r.output);
    return parse_sbatch_job_id(r.output);
  };
  if (!runs.empty()) {
    const fs::path array = slurm_dir / "sweep.sbatch";
    write_file_atomically(array.string(),
                          slurm_array_script(o, sweep_dir, runs, sweep_binary, areq, workdir));
    jobs.array_job = submit({array.string()});
  }
  const fs::path report = slurm_dir / "report.sbatch";
  write_file_atomically(report.string(), slurm_report_script(o, sweep_dir, sweep_binary, workdir));
  if (jobs.array_job.empty())
    jobs.report_job = submit({report.string()});
  else
    jobs.report_job = submit({"--dependency=afterany:" + jobs.array_job, report.string()});
  return jobs;
}

}  // namespace areq
