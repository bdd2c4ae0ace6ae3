// `areq sweep plan|run|status|task|report` (DESIGN §9, docs/cluster.md): a list of training runs
// (presets × seeds × overrides, or a sweep file such as configs/sweeps/fig3.yaml) started on this
// machine (--backend local) or as a Slurm job array (--backend slurm), watched and summarised
// from the run folders alone. Starts `areq train` processes; links no learner.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "app/commands.h"
#include "env/scenario.h"
#include "env/strings.h"
#include "sweep/backends.h"
#include "sweep/run_folder.h"
#include "sweep/sweep_archive.h"
#include "sweep/sweep_report.h"
#include "sweep/sweep_spec.h"
#include "sweep/sweep_store.h"
#include "sweep/sweep_task.h"
#include "viz/run_provenance.h"
#include "viz/subprocess.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

struct SweepArgs {
  // What to run.
  std::string sweep;  // sweep file name or path
  std::string scale;
  std::vector<std::string> presets;  // comma lists, CLI11 splits them
  int seeds = 0;                     // 0: the sweep file's seeds, else 1 seed (0)
  std::string scenario;
  std::vector<std::string> overrides;
  std::vector<std::string> grid;  // KEY=[v1, v2, ...]
  std::string out;
  // How.
  std::string backend = "local";
  int jobs = 0;  // 0: the number of cores
  std::string areq;
  bool dry_run = false;
  bool retry_failed = false;
  SlurmOptions slurm;
  // status / task / report
  std::string dir;
  std::string run;
};

// The running binary, which runs `sweep task` and `sweep report` (and `train` unless --areq).
std::string self_binary() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  return p.string();
}

std::string absolute(const std::string& path) {
  return fs::absolute(path).lexically_normal().string();
}

SweepSpec build_spec(const SweepArgs& a) {
  SweepSpec spec;
  if (!a.sweep.empty()) {
    spec = load_sweep_file(find_sweep_file(a.sweep), a.scale);
    if (!a.presets.empty()) {
      for (const std::string& p : a.presets) {
        bool in_file = false;
        for (const std::string& q : spec.presets) in_file |= p == q;
        if (!in_file)
          throw ConfigError("--presets " + p + ": not a preset of sweep " + a.sweep + " [" +
                            join(spec.presets) + "]");
      }
      spec.presets = a.presets;
      std::vector<std::pair<std::string, std::vector<std::string>>> kept;
      for (const auto& po : spec.preset_overrides)
        for (const std::string& p : spec.presets)
          if (po.first == p) kept.push_back(po);
      spec.preset_overrides = kept;
    }
  } else {
    if (!a.scale.empty()) throw ConfigError("--scale " + a.scale + " needs --sweep (a sweep file)");
    if (a.presets.empty())
      throw ConfigError("name the runs: --presets a,b,... (and --seeds N), or --sweep FILE");
    spec.presets = a.presets;
    spec.seeds = {0};
  }
  if (a.seeds < 0 || a.seeds > kMaxSweepSeeds)
    throw ConfigError("--seeds " + std::to_string(a.seeds) + ": expected a count in [1, " +
                      std::to_string(kMaxSweepSeeds) + "]");
  if (a.seeds > 0) {
    spec.seeds.clear();
    for (int s = 0; s < a.seeds; ++s) spec.seeds.push_back(s);
  }
  if (!a.scenario.empty()) spec.scenario = a.scenario;
  spec.overrides.insert(spec.overrides.end(), a.overrides.begin(), a.overrides.end());
  for (const std::string& g : a.grid) {
    const size_t eq = g.find('=');
    std::string key;
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("--grid " + g + ": expected KEY=[value, value, ...]");
    key = g.substr(0, eq);
    std::string values_text = g.substr(eq + 1);
    std::vector<std::string> values;
    if (values_text.size() >= 2 && values_text.front() == '[' && values_text.back() == ']') {
      // A flow list: split on top-level commas (a value may itself be a [list]).
      int depth = 0;
      std::string cur;
      for (size_t i = 1; i + 1 < values_text.size(); ++i) {
        const char c = values_text[i];
        if (c == '[') ++depth;
        if (c == ']') --depth;
        if (c == ',' && depth == 0) {
          values.push_back(cur);
          cur.clear();
        } else {
          cur += c;
        }
      }
      values.push_back(cur);
    }
    for (std::string& v : values) {
      v.erase(0, v.find_first_not_of(' '));
      v.erase(v.find_last_not_of(' ') + 1);
    }
    if (values.empty() || values.front().empty())
      throw ConfigError("--grid " + g + ": expected KEY=[value, value, ...]");
    // A key of the file's grid takes the command's values (one axis per key); a new key adds
    // an axis.
    bool replaced = false;
    for (auto& axis : spec.grid)
      if (axis.first == key) {
        axis.second = values;
        replaced = true;
      }
    if (!replaced) spec.grid.emplace_back(key, values);
  }
  return spec;
}

std::vector<std::string> thread_overrides() { return {"torch_threads=1", "blas_threads=1"}; }

std::string default_out(const SweepSpec& spec) {
  return "results/" + spec.name + (spec.scale.empty() ? "" : "-" + spec.scale);
}

std::string plan_line(const std::string& out, const SweepRun& r) {
  std::string line = run_dir_of(out, r.name) + "  preset=" + r.preset +
                     " seed=" + std::to_string(r.seed) + " t_max=" + std::to_string(r.t_max);
  if (!r.scenario.empty()) line += " scenario=" + r.scenario;
  line += " set=[" + join(r.overrides, " ") + "]";
  return line;
}

SlurmOptions slurm_options(const SweepArgs& a, const SweepSpec& spec) {
  SlurmOptions o = a.slurm;
  if (o.job_name.empty())
    o.job_name = "areq-" + spec.name + (spec.scale.empty() ? "" : "-" + spec.scale);
  if (o.cpus_per_task < 1) throw ConfigError("--cpus-per-task must be >= 1");
  if (o.max_running < 0) throw ConfigError("--max-running must be >= 0 (0: no throttle)");
  if (o.warn_seconds < 1) throw ConfigError("--warn-seconds must be >= 1");
  return o;
}

// The runs that need a task: not complete (DONE, and evaluated when the sweep asks for it), and
// not FAILED (unless --retry-failed cleared it).
std::vector<std::string> runs_to_start(const std::string& out, const std::vector<SweepRun>& runs,
                                       int64_t eval_episodes) {
  std::vector<std::string> names;
  for (const SweepRun& r : runs) {
    const fs::path dir = run_dir_of(out, r.name);
    if (run_complete(dir.string(), eval_episodes)) {
      std::cout << "done already: " << dir.string() << std::endl;
      continue;
    }
    if (fs::exists(dir / kFailedMarker)) {
      std::cout << "failed already: " << dir.string() << " (see its " << kFailedMarker
                << "; --retry-failed runs it again)" << std::endl;
      continue;
    }
    names.push_back(r.name);
  }
  return names;
}

// `areq --help` lists the subcommands; an env-only build lists no `train`.
void check_train_binary(const std::string& areq) {
  ProcessResult r;
  try {
    r = run_process({areq, "--help"});
  } catch (const std::exception& e) {
    throw ConfigError("--areq " + areq + ": " + e.what());
  }
  if (r.exit_code != 0 || r.output.find("\n  train ") == std::string::npos)
    throw ConfigError("--areq " + areq +
                      ": this binary has no `train` subcommand (an AREQ_ENV_ONLY build?); pass "
                      "--areq with a LibTorch build of areq");
}

int run_plan_or_run(const SweepArgs& a, bool run) {
  if (a.backend != "local" && a.backend != "slurm")
    throw ConfigError("--backend " + a.backend + ": expected local or slurm");
  const SweepSpec spec = build_spec(a);
  const std::vector<SweepRun> runs = expand_sweep(spec, thread_overrides());
  const std::string out = absolute(a.out.empty() ? default_out(spec) : a.out);
  const std::string self = self_binary();
  const std::string areq = a.areq.empty() ? self : absolute(a.areq);
  const std::string workdir = fs::current_path().string();

  SweepFile added{spec.name, spec.scale, runs, spec.figures, spec.claims, spec.eval_episodes};
  SweepFile merged = added;
  if (fs::exists(sweep_json_path(out))) merged = merge_sweep(read_sweep_json(out), added);

  if (!run || a.dry_run) {
    for (const SweepRun& r : runs) std::cout << plan_line(out, r) << "\n";
    std::cout << runs.size() << " runs (" << spec.presets.size() << " presets x "
              << spec.seeds.size() << " seeds" << (spec.grid.empty() ? "" : " x the grid")
              << "), backend " << a.backend << "\n";
    if (a.backend == "slurm") {
      const SlurmOptions o = slurm_options(a, spec);
      std::vector<std::string> names;
      for (const SweepRun& r : runs) names.push_back(r.name);
      std::cout << "--- " << out << "/slurm/sweep.sbatch\n"
                << slurm_array_script(o, out, names, self, areq, workdir) << "--- " << out
                << "/slurm/report.sbatch (sbatch --dependency=afterany:<array job>)\n"
                << slurm_report_script(o, out, self, workdir);
    }
    return 0;
  }

  check_train_binary(areq);
  fs::create_directories(fs::path(out) / "logs");
  write_sweep_json(out, merged);
  if (a.retry_failed)
    for (const SweepRun& r : runs) {
      const fs::path dir = run_dir_of(out, r.name);
      if (fs::exists(dir / kFailedMarker)) {
        fs::remove(dir / kFailedMarker);
        fs::remove(dir / kAttemptsFile);
        std::cout << "retrying: " << dir.string() << std::endl;
      }
    }
  const std::vector<std::string> names = runs_to_start(out, runs, merged.eval_episodes);

  if (a.backend == "slurm") {
    const SlurmOptions o = slurm_options(a, spec);
    const SlurmJobs jobs = submit_slurm(o, out, names, self, areq, workdir);
    if (jobs.array_job.empty())
      std::cout << "no run to start; ";
    else
      std::cout << "submitted job array " << jobs.array_job << " (" << names.size()
                << " tasks): " << out << "/slurm/sweep.sbatch\n";
    std::cout << "submitted report job " << jobs.report_job
              << (jobs.array_job.empty() ? "" : " (afterany:" + jobs.array_job + ")") << ": " << out
              << "/slurm/report.sbatch\n"
              << "watch: " << self << " sweep status " << out << std::endl;
    return 0;
  }
  LocalOptions lo;
  lo.sweep_dir = out;
  lo.runs = names;
  lo.sweep_binary = self;
  lo.areq = areq;
  lo.eval_episodes = merged.eval_episodes;
  lo.jobs = a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
  int code = run_local(lo, std::cout);
  if (code == kExitStopped) return code;
  // Runs marked FAILED before this call count as failed too.
  for (const SweepRun& r : runs)
    if (fs::exists(fs::path(run_dir_of(out, r.name)) / kFailedMarker)) code = 1;
  const int report = write_report(out, std::cout);
  return code != 0 ? code : report;
}

// The build of a run's last provenance.json entry (viz/run_provenance.h), or why there is none.
std::string last_build(const std::string& run_dir) {
  try {
    const std::vector<nlohmann::json> entries = read_provenance(run_dir);
    return entries.empty() ? std::string("(not recorded)") : build_text(entries.back());
  } catch (const ConfigError& e) {
    return std::string("? (") + e.what() + ")";
  }
}

int run_status(const SweepArgs& a) {
  const std::string out = a.dir;
  std::vector<std::string> names;
  std::vector<int64_t> t_max;
  int64_t eval_episodes = 0;
  if (fs::exists(sweep_json_path(out))) {
    const SweepFile sweep = read_sweep_json(out);
    eval_episodes = sweep.eval_episodes;
    for (const SweepRun& r : sweep.runs) {
      names.push_back(r.name);
      t_max.push_back(r.t_max);
    }
  } else {
    // A folder of run folders (e.g. written by an older sweep script): every subfolder with a
    // config.yaml.
    if (!fs::is_directory(out)) throw ConfigError("sweep status: no folder " + out);
    for (const auto& e : fs::directory_iterator(out))
      if (fs::exists(e.path() / "config.yaml")) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    t_max.assign(names.size(), -1);
    if (names.empty())
      throw ConfigError("sweep status: " + out + " has no sweep.json and no run folders");
  }
  const std::string host = short_hostname();
  int counts[4] = {0, 0, 0, 0};
  size_t width = 0;
  for (const std::string& n : names) width = std::max(width, n.size());
  for (size_t i = 0; i < names.size(); ++i) {
    const RunStatus s = classify_run(run_dir_of(out, names[i]), host, process_alive, eval_episodes);
    ++counts[static_cast<int>(s.phase)];
    std::ostringstream line;
    line << names[i] << std::string(width + 2 - names[i].size(), ' ') << phase_name(s.phase);
    auto progress = [&] {
      if (s.t_env >= 0) {
        line << "  t_env " << s.t_env;
        if (t_max[i] > 0) line << "/" << t_max[i];
      }
      if (s.test_success >= 0) line << "  test success " << s.test_success;
      if (s.eval_success >= 0)
        line << ", " << s.eval_success << " on " << eval_episodes << " episodes";
    };
    switch (s.phase) {
      case RunPhase::kDone:
        progress();
        break;
      case RunPhase::kRunning:
        progress();
        if (const double minutes = s.env_steps_per_s > 0 ? static_cast<double>(t_max[i] - s.t_env) /
                                                               s.env_steps_per_s / 60
                                                         : 0;
            minutes > 0 && minutes < 1e9) {  // > 0: a known rate and t_max ahead
          line << "  ~" << static_cast<int64_t>(std::ceil(minutes)) << " min of training left at "
               << static_cast<int64_t>(std::lround(s.env_steps_per_s)) << " env steps/s";
        }
        line << "  (" << s.where << ")";
        break;
      case RunPhase::kWaiting:
        if (s.checkpoint_t_env >= 0)
          line << "  resumes from the checkpoint at t_env " << s.checkpoint_t_env;
        else
          line << "  not started";
        if (!s.detail.empty()) line << "  (" << s.detail << ")";
        break;
      case RunPhase::kFailed:
        line << "  " << s.detail;
        if (!s.log.empty()) line << "  (log: " << s.log << ")";
        break;
    }
    if (s.phase == RunPhase::kDone || s.phase == RunPhase::kRunning)
      line << "  built by " << last_build(run_dir_of(out, names[i]));
    std::cout << line.str() << "\n";
  }
  std::cout << names.size() << " runs: " << counts[0] << " done, " << counts[1] << " running, "
            << counts[2] << " waiting, " << counts[3] << " failed" << std::endl;
  return 0;
}

int run_archive(const SweepArgs& a) {
  const ArchiveResult r = archive_sweep(a.dir, a.out);
  for (const std::string& name : r.archived) std::cout << "archived: " << name << "\n";
  for (const std::string& name : r.incomplete)
    std::cout << "left out (not complete): " << name << "\n";
  std::cout << r.archived.size() << " of " << r.archived.size() + r.incomplete.size()
            << " runs archived in " << a.out << std::endl;
  return 0;
}

int run_task_command(const SweepArgs& a) {
  const std::string out = absolute(a.dir);
  TaskOptions t;
  t.sweep_dir = out;
  const SweepFile sweep = read_sweep_json(out);
  t.run = find_run(sweep, a.run);
  t.eval_episodes = sweep.eval_episodes;
  t.areq = a.areq.empty() ? self_binary() : absolute(a.areq);
  t.host = short_hostname();
  const char* job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (job && task) t.slurm_job = std::string(job) + "_" + task;
  return run_task(t, std::cout);
}

void add_spec_options(CLI::App* sub, SweepArgs& a) {
  sub->add_option("--sweep", a.sweep,
                  "Sweep file: a name in configs/sweeps/ (e.g. fig3) or a YAML path");
  sub->add_option("--scale", a.scale, "Scale of the sweep file (e.g. smoke, quick, paper)");
  sub->add_option("--presets", a.presets,
                  "Presets, comma-separated (with --sweep: a subset of the file's)")
      ->delimiter(',');
  sub->add_option("--seeds", a.seeds, "Seeds 0..N-1 (default: the sweep file's, else 1)");
  sub->add_option("--scenario", a.scenario, "Scenario of every run (overrides the presets')");
  sub->add_option("--set", a.overrides, "key=value for every run (repeatable; after the file's)");
  sub->add_option("--grid", a.grid,
                  "KEY=[v1, v2, ...]: one run per value (repeatable: the product)");
  sub->add_option("--out", a.out, "Sweep folder (default results/NAME[-SCALE])");
  sub->add_option("--backend", a.backend, "local (this machine) or slurm (a job array)")
      ->capture_default_str();
  sub->add_option("--areq", a.areq,
                  "The areq binary that runs `train` (default: this one, /proc/self/exe)");
  sub->add_option("--jobs", a.jobs, "local: runs at once (default: the number of cores)")
      ->check(CLI::Range(1, 1024));  // run_local's kMaxJobs
  sub->add_option("--partition", a.slurm.partition, "slurm: --partition of each task");
  sub->add_option("--time", a.slurm.time, "slurm: --time of each task (e.g. 24:00:00)");
  sub->add_option("--mem", a.slurm.mem, "slurm: --mem of each task (e.g. 8G)");
  sub->add_option("--account", a.slurm.account, "slurm: --account");
  sub->add_option("--cpus-per-task", a.slurm.cpus_per_task, "slurm: --cpus-per-task")
      ->capture_default_str();
  sub->add_option("--max-running", a.slurm.max_running,
                  "slurm: tasks running at once (the array's % throttle; 0: no limit)")
      ->capture_default_str();
  sub->add_option("--warn-seconds", a.slurm.warn_seconds,
                  "slurm: seconds before the time limit that a task is warned (checkpoint, "
                  "requeue)")
      ->capture_default_str();
  sub->add_option("--slurm-extra", a.slurm.extra,
                  "slurm: one more #SBATCH option for the tasks, e.g. --qos=low (repeatable)");
  sub->add_option("--job-name", a.slurm.job_name, "slurm: job name (default areq-NAME[-SCALE])");
}

}  // namespace

Command add_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Sweeps of training runs on this machine or a Slurm cluster (docs/cluster.md)");
  sweep->require_subcommand(1);
  CLI::App* plan = sweep->add_subcommand("plan", "Print the runs (and Slurm scripts) of a sweep");
  add_spec_options(plan, *a);
  CLI::App* run =
      sweep->add_subcommand("run", "Start a sweep: skip finished runs, resume the rest");
  add_spec_options(run, *a);
  run->add_flag("--dry-run", a->dry_run, "Print what `plan` prints; start and submit nothing");
  run->add_flag("--retry-failed", a->retry_failed,
                "Clear the FAILED markers of the sweep's runs and run them again");
  CLI::App* status = sweep->add_subcommand("status", "One line per run of a sweep folder");
  status->add_option("dir", a->dir, "Sweep folder")->required();
  CLI::App* task = sweep->add_subcommand(
      "task", "Start or resume one run of a sweep folder (what each backend's task runs)");
  task->add_option("dir", a->dir, "Sweep folder")->required();
  task->add_option("run", a->run, "Run name (a folder of the sweep)")->required();
  task->add_option("--areq", a->areq, "The areq binary that runs `train` (default: this one)");
  CLI::App* report = sweep->add_subcommand(
      "report", "Draw the sweep's figures, summary.md and claims.md from its runs");
  report->add_option("dir", a->dir, "Sweep folder")->required();
  CLI::App* archive = sweep->add_subcommand(
      "archive", "Copy what the report needs of each complete run (no checkpoints) to --out");
  archive->add_option("dir", a->dir, "Sweep folder")->required();
  archive->add_option("--out", a->out, "Archive folder (a sweep folder of its own)")->required();
  return [a, plan, run, status, task, report, archive] {
    if (plan->parsed()) return run_plan_or_run(*a, false);
    if (run->parsed()) return run_plan_or_run(*a, true);
    if (status->parsed()) return run_status(*a);
    if (task->parsed()) return run_task_command(*a);
    if (report->parsed()) return write_report(a->dir, std::cout);
    if (archive->parsed()) return run_archive(*a);
    return 2;
  };
}

}  // namespace areq
