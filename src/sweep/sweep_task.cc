// One sweep task: start / resume / skip, run train, forward signals, record (see sweep_task.h).
#include "sweep/sweep_task.h"
#include "common/file_io.h"
#include "common/json_integer.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "sweep/run_folder.h"
#include "sweep/sweep_store.h"

extern char** environ;

namespace areq {

namespace fs = std::filesystem;

namespace {

// The signal handler only records what came and who sent it; the wait loop passes it on.
volatile sig_atomic_t g_signal = 0;
volatile sig_atomic_t g_sender = 0;

void record_signal(int sig, siginfo_t* info, void*) {
  g_sender = info ? info->si_pid : 0;
  g_signal = sig;
}

const int kForwarded[] = {SIGTERM, SIGINT, SIGHUP, SIGUSR1};

void install_recording() {
  struct sigaction sa {};
  sa.sa_sigaction = record_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_SIGINFO;
  for (int sig : kForwarded) sigaction(sig, &sa, nullptr);
  g_signal = 0;
}

void restore_default_signals() {
  for (int sig : kForwarded) signal(sig, SIG_DFL);
}

// Slurm's step daemon signals every process of a job (scancel, the time limit, a preemption),
// train included: passing its signal on would deliver it twice, which train reads as "stop at
// once". Everything else (the batch shell's warning, the local pool, a user's kill) is passed on.
bool reaches_train_directly(pid_t sender) {
  if (sender <= 0) return false;
  std::ifstream comm("/proc/" + std::to_string(sender) + "/comm");
  std::string name;
  std::getline(comm, name);
  return name == "slurmstepd";
}

void write_text(const fs::path& path, const std::string& text) {
  write_file_atomically(path.string(), text);
}

void append_line(const fs::path& path, const std::string& line) {
  std::ofstream out(path, std::ios::app);
  out << line << "\n";
  if (!out) throw std::runtime_error("cannot append to " + path.string());
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S", std::localtime(&t));
  return buf;
}

// Removes what an earlier attempt without a checkpoint left, keeping the sweep's attempt record.
void clear_run_folder(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().filename() != kAttemptsFile) fs::remove_all(entry.path());
}

// Spawns argv with stdout and stderr appended to `log`, in a process group of its own (so a
// terminal's Ctrl-C reaches it once, through this task), and waits for it, forwarding signals.
int spawn_and_wait(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  install_recording();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    restore_default_signals();
    throw std::runtime_error("cannot run '" + argv[0] + "': " + std::strerror(rc));
  }
  // Polled (10 Hz) rather than a blocking waitpid, so that a signal recorded just before the
  // call is still passed on at once.
  int status = 0;
  for (;;) {
    if (g_signal != 0) {
      const int sig = g_signal;
      const pid_t sender = g_sender;
      g_signal = 0;
      if (!reaches_train_directly(sender)) kill(pid, sig);
    }
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      restore_default_signals();
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    usleep(100 * 1000);
  }
  restore_default_signals();
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

nlohmann::json attempt_json(const Attempt& a) {
  return {{"action", a.action},   {"exit_code", a.exit_code}, {"last_line", a.last_line},
          {"seconds", a.seconds}, {"host", a.host},           {"slurm_job", a.slurm_job},
          {"ended", now_text()}};
}

std::string format_seconds(double s) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(0);
  o << s;
  return o.str();
}

}  // namespace

std::vector<Attempt> read_attempts(const std::string& run_dir) {
  std::vector<Attempt> attempts;
  std::ifstream in(fs::path(run_dir) / kAttemptsFile);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      Attempt a;
      a.action = j.at("action").get<std::string>();
      a.exit_code = json_integer<int>(j.at("exit_code"), "exit_code");
      a.last_line = j.at("last_line").get<std::string>();
      a.seconds = j.value("seconds", 0.0);
      a.host = j.value("host", "");
      a.slurm_job = j.value("slurm_job", "");
      attempts.push_back(a);
    } catch (const std::exception&) {
      // A line cut short by a crash: not an attempt.
    }
  }
  return attempts;
}

std::string failure_verdict(const std::vector<Attempt>& attempts) {
  std::vector<const Attempt*> failed;
  for (const Attempt& a : attempts)
    if (a.exit_code != kExitOk && a.exit_code != kExitStopped) failed.push_back(&a);
  if (failed.empty()) return "";
  const Attempt& last = *failed.back();
  if (last.exit_code == kExitDiverged) return "diverged (exit 3)";
  if (failed.size() >= 2) {
    const Attempt& before = *failed[failed.size() - 2];
    if (before.exit_code == last.exit_code && before.last_line == last.last_line)
      return "the same failure twice (exit " + std::to_string(last.exit_code) + ")";
  }
  if (static_cast<int>(failed.size()) >= kMaxFailedAttempts)
    return std::to_string(failed.size()) + " failed attempts";
  return "";
}

std::vector<std::string> train_command(const SweepRun& run, const std::string& run_dir,
                                       const std::string& areq, bool resume) {
  std::vector<std::string> cmd = {areq, "train"};
  if (resume) {
    cmd.insert(cmd.end(), {"--resume", run_dir});
    for (const std::string& o : run.overrides)
      if (is_resume_override(o)) cmd.insert(cmd.end(), {"--set", o});
    return cmd;
  }
  cmd.insert(cmd.end(),
             {"--config", run.preset, "--seed", std::to_string(run.seed), "--out", run_dir});
  if (!run.scenario.empty()) cmd.insert(cmd.end(), {"--scenario", run.scenario});
  for (const std::string& o : run.overrides) cmd.insert(cmd.end(), {"--set", o});
  return cmd;
}

std::vector<std::string> eval_command(const std::string& run_dir, const std::string& areq,
                                      int64_t episodes) {
  return {areq,
          "eval",
          "--run",
          run_dir,
          "--episodes",
          std::to_string(episodes),
          "--all-checkpoints",
          "--csv",
          (fs::path(run_dir) / eval_file_name(episodes)).string()};
}

namespace {

// The evaluation of a trained run's every checkpoint (TaskOptions::eval_episodes), logged like
// train. 0 when done; 75 when a signal stopped it (the file is written only at its end, so the
// next task evaluates again); any other failure marks the run FAILED (--retry-failed retries).
int evaluate_run(const TaskOptions& opt, const fs::path& dir, const std::string& log,
                 std::ostream& out) {
  const std::vector<std::string> cmd = eval_command(dir.string(), opt.areq, opt.eval_episodes);
  std::string shown;
  for (const std::string& a : cmd) shown += (shown.empty() ? "" : " ") + a;
  append_line(log,
              "=== areq sweep: evaluate " + opt.run.name + " at " + now_text() + " on " + opt.host);
  append_line(log, "=== " + shown);
  const uintmax_t log_start = fs::file_size(log);
  out << "evaluate: " << dir.string() << " (" << opt.eval_episodes
      << " test episodes per checkpoint)" << std::endl;
  const auto t0 = std::chrono::steady_clock::now();
  const int code = spawn_and_wait(cmd, log);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (code == kExitOk && run_complete(dir.string(), opt.eval_episodes)) {
    out << "evaluated: " << dir.string() << " (" << format_seconds(seconds) << " s)" << std::endl;
    return 0;
  }
  if (code == kExitStopped) {
    out << "stopped: " << dir.string() << " (exit 75 during the evaluation; "
        << format_seconds(seconds) << " s)" << std::endl;
    return code;
  }
  std::string why = last_line(read_text_or_empty(log).substr(log_start));
  if (why.empty()) why = "(no output)";
  write_text(dir / kFailedMarker, "exit " + std::to_string(code) +
                                      ", the evaluation failed: " + why + "\nlog: " + log + "\n");
  out << "FAILED: " << dir.string() << " (the evaluation, exit " << code << ": " << why
      << "; log: " << log << ")" << std::endl;
  return code == 0 ? 1 : code;
}

}  // namespace

int run_task(const TaskOptions& opt, std::ostream& out) {
  const fs::path dir = run_dir_of(opt.sweep_dir, opt.run.name);
  const std::string log = log_path_of(opt.sweep_dir, opt.run.name);
  if (run_complete(dir.string(), opt.eval_episodes)) {
    out << "done already: " << dir.string() << std::endl;
    return 0;
  }
  if (fs::exists(dir / kFailedMarker)) {
    std::string why = read_text_or_empty((dir / kFailedMarker).string());
    why = why.substr(0, why.find('\n'));
    out << "failed already: " << dir.string() << " (" << why << "; " << kFailedMarker
        << " holds the log path; remove it or use --retry-failed to run it again)" << std::endl;
    return 1;
  }

  RunningMarker marker;
  if (read_running_marker(dir.string(), marker)) {
    const bool mine = !opt.slurm_job.empty() && marker.slurm_job == opt.slurm_job;
    const bool stale = marker.host == opt.host && !process_alive(marker.pid);
    if (!mine && !stale) {
      out << "running elsewhere: " << dir.string() << " (host " << marker.host << " pid "
          << marker.pid << (marker.slurm_job.empty() ? "" : ", slurm job " + marker.slurm_job)
          << "; not started twice)" << std::endl;
      return 0;
    }
  }

  const std::string running = nlohmann::json({{"host", opt.host},
                                              {"pid", static_cast<int64_t>(getpid())},
                                              {"slurm_job", opt.slurm_job}})
                                  .dump() +
                              "\n";
  if (fs::exists(dir / kDoneMarker)) {  // trained; only the evaluation is missing
    fs::create_directories(fs::path(log).parent_path());
    write_text(dir / kRunningMarker, running);
    append_line(log, "=== areq sweep: " + opt.run.name + " is trained");
    const int code = evaluate_run(opt, dir, log, out);
    fs::remove(dir / kRunningMarker);
    return code;
  }
  const int64_t checkpoint = newest_checkpoint(dir.string());
  const bool resume = checkpoint >= 0;
  fs::create_directories(dir);
  fs::create_directories(fs::path(log).parent_path());
  if (!resume) clear_run_folder(dir);
  write_text(dir / kRunningMarker, running);
  const std::vector<std::string> cmd = train_command(opt.run, dir.string(), opt.areq, resume);
  std::string header = "=== areq sweep: " + std::string(resume ? "resume" : "start") + " " +
                       opt.run.name + " at " + now_text() + " on " + opt.host;
  if (!opt.slurm_job.empty()) header += " (slurm job " + opt.slurm_job + ")";
  append_line(log, header);
  std::string shown;
  for (const std::string& a : cmd) shown += (shown.empty() ? "" : " ") + a;
  append_line(log, "=== " + shown);
  const uintmax_t log_start = fs::file_size(log);

  out << "start: " << dir.string()
      << (resume ? " (resume from the checkpoint at t_env " + std::to_string(checkpoint) + ")" : "")
      << std::endl;
  const auto t0 = std::chrono::steady_clock::now();
  int code = 0;
  try {
    code = spawn_and_wait(cmd, log);
  } catch (const std::exception&) {
    fs::remove(dir / kRunningMarker);
    throw;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  Attempt attempt;
  attempt.action = resume ? "resume" : "start";
  attempt.exit_code = code;
  attempt.last_line = last_line(read_text_or_empty(log).substr(log_start));
  if (attempt.last_line.empty()) attempt.last_line = "(no output)";
  attempt.seconds = seconds;
  attempt.host = opt.host;
  attempt.slurm_job = opt.slurm_job;
  append_line(dir / kAttemptsFile, attempt_json(attempt).dump());

  if (code == kExitOk) {
    // train writes DONE itself as its last act ({"t_env", "wall_time_s"}, which a later
    // `train --resume` reads to see that the run is complete); an older train did not.
    if (!fs::exists(dir / kDoneMarker))
      write_text(dir / kDoneMarker, format_seconds(seconds) + "\n");
    out << "finished: " << dir.string() << " (" << format_seconds(seconds) << " s)" << std::endl;
    const int eval_code = opt.eval_episodes > 0 ? evaluate_run(opt, dir, log, out) : 0;
    fs::remove(dir / kRunningMarker);
    return eval_code;
  }
  if (code == kExitStopped) {
    fs::remove(dir / kRunningMarker);
    out << "stopped: " << dir.string() << " (exit 75: checkpointed, resumable; "
        << format_seconds(seconds) << " s)" << std::endl;
    return code;
  }
  const std::string verdict = failure_verdict(read_attempts(dir.string()));
  if (!verdict.empty()) {
    write_text(dir / kFailedMarker, "exit " + std::to_string(code) + ", " + verdict + ": " +
                                        attempt.last_line + "\nlog: " + log + "\n");
    fs::remove(dir / kRunningMarker);
    out << "FAILED: " << dir.string() << " (exit " << code << ", " << verdict << ": "
        << attempt.last_line << "; log: " << log << ")" << std::endl;
    return code;
  }
  fs::remove(dir / kRunningMarker);
  out << "failed: " << dir.string() << " (exit " << code << ": " << attempt.last_line
      << "; log: " << log << "; it is tried again)" << std::endl;
  return code;
}

}  // namespace areq
