// The Slurm backend's scripts (sweep/backends.h, DESIGN §9): the sbatch options each setting
// becomes, and the array task's shell run for real without Slurm (a fake `sweep task` and a fake
// `scontrol` on PATH): the warning signal is passed on and a stopped task requeues itself, a
// failed attempt is requeued until the run is marked FAILED, a finished one is not.
#include "sweep/backends.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "common/files.h"

extern char** environ;

namespace areq {
namespace {

namespace fs = std::filesystem;

bool has_line(const std::string& text, const std::string& line) {
  return ("\n" + text).find("\n" + line + "\n") != std::string::npos;
}

TEST(SlurmScript, CarriesEveryOption) {
  SlurmOptions o;
  o.job_name = "areq-fig3-smoke";
  o.partition = "gpu";
  o.time = "2-00:00:00";
  o.mem = "8G";
  o.account = "proj42";
  o.cpus_per_task = 2;
  o.max_running = 3;
  o.warn_seconds = 600;
  o.extra = {"--qos=low", "--constraint=avx2"};
  const std::string s = slurm_array_script(o, "/r/fig3", {"areq__seed0", "qplex__seed0", "x y"},
                                           "/b/areq", "/t/areq", "/work dir");
  EXPECT_EQ(s.substr(0, 12), "#!/bin/bash\n");
  for (const char* line : {"#SBATCH --job-name=areq-fig3-smoke",
                           "#SBATCH --array=0-2%3",
                           "#SBATCH --requeue",
                           "#SBATCH --signal=B:USR1@600",
                           "#SBATCH --open-mode=append",
                           "#SBATCH --output=/r/fig3/slurm/%A_%a.out",
                           "#SBATCH --chdir=/work dir",
                           "#SBATCH --cpus-per-task=2",
                           "#SBATCH --partition=gpu",
                           "#SBATCH --time=2-00:00:00",
                           "#SBATCH --mem=8G",
                           "#SBATCH --account=proj42",
                           "#SBATCH --qos=low",
                           "#SBATCH --constraint=avx2",
                           "sweep=/r/fig3",
                           "areq_sweep=/b/areq",
                           "areq_train=/t/areq",
                           "  areq__seed0  # task 0",
                           "  qplex__seed0  # task 1",
                           "  'x y'  # task 2"})
    EXPECT_TRUE(has_line(s, line)) << "missing: " << line << "\n" << s;
  // Every #SBATCH line comes before the first command (sbatch stops reading at it).
  EXPECT_LT(s.rfind("#SBATCH"), s.find("\nset -u"));

  SlurmOptions plain;
  plain.job_name = "j";
  const std::string p = slurm_array_script(plain, "/r", {"a", "b"}, "/b", "/b", "/w");
  EXPECT_TRUE(has_line(p, "#SBATCH --array=0-1"));
  EXPECT_TRUE(has_line(p, "#SBATCH --signal=B:USR1@300"));
  EXPECT_EQ(p.find("--partition"), std::string::npos);
  EXPECT_EQ(p.find("--time"), std::string::npos);
  EXPECT_EQ(p.find("--mem"), std::string::npos);

  const std::string r = slurm_report_script(o, "/r/fig3", "/b/areq", "/w");
  EXPECT_TRUE(has_line(r, "#SBATCH --job-name=areq-fig3-smoke-report"));
  EXPECT_TRUE(has_line(r, "#SBATCH --partition=gpu"));
  EXPECT_TRUE(has_line(r, "#SBATCH --time=00:30:00"));
  EXPECT_TRUE(has_line(r, "exec /b/areq sweep report /r/fig3"));
  EXPECT_EQ(r.find("--qos"), std::string::npos);  // --slurm-extra is for the tasks

  // No quoting applies in #SBATCH lines: a newline in a value (a sweep named "x\nid;#") would
  // start a shell command in every task, so it is refused.
  auto refused = [&](SlurmOptions bad, const std::string& dir, const std::string& part) {
    try {
      slurm_array_script(bad, dir, {"a"}, "/b", "/b", "/w");
      ADD_FAILURE() << "accepted: " << part;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
    EXPECT_THROW(slurm_report_script(bad, dir, "/b", "/w"), std::invalid_argument) << part;
  };
  SlurmOptions newline = plain;
  newline.job_name = "areq-x\nid;#";
  refused(newline, "/r", "the job name 'areq-x\nid;#' holds a control character");
  SlurmOptions account = plain;
  account.account = "a\rb";
  refused(account, "/r", "--account");
  refused(plain, "/r/a\nb", "the path '/r/a\nb'");
}

TEST(SlurmScript, JobIdsAndQuoting) {
  EXPECT_EQ(parse_sbatch_job_id("1234\n"), "1234");
  EXPECT_EQ(parse_sbatch_job_id("77;cluster2\n"), "77");
  EXPECT_THROW(parse_sbatch_job_id("sbatch: error: Batch job submission failed\n"),
               std::runtime_error);
  EXPECT_EQ(shell_quote("/a/b-c_1.x"), "/a/b-c_1.x");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote(""), "''");
}

// Runs the array script for task 1 with a fake `areq` (its `sweep task` runs TASK_BODY) and a
// fake scontrol that records its arguments; sends SIGUSR1 to the script once the task runs when
// `warn` is set. Returns the script's exit code.
struct ScriptRun : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    dir = test::fresh_test_dir("areq_slurm_script_");
    fs::create_directories(dir / "bin");
    fs::create_directories(dir / "sweep" / "run_b");
    test::write_text(dir / "bin" / "scontrol",
                     "#!/bin/bash\necho \"$@\" >> '" + (dir / "scontrol.txt").string() + "'\n");
    fs::permissions(dir / "bin" / "scontrol", fs::perms::owner_all);
  }
  void TearDown() override { fs::remove_all(dir); }
  int run(const std::string& task_body, bool warn) {
    const fs::path fake = dir / "fake_areq";
    test::write_text(fake, "#!/bin/bash\necho \"$@\" > '" + (dir / "task_args.txt").string() +
                               "'\n" + task_body + "\n");
    fs::permissions(fake, fs::perms::owner_all);
    SlurmOptions o;
    o.job_name = "t";
    const fs::path script = dir / "sweep.sbatch";
    test::write_text(script, slurm_array_script(o, (dir / "sweep").string(), {"run_a", "run_b"},
                                                fake.string(), "/train/areq", dir.string()));
    std::vector<std::string> env_text = {"PATH=" + (dir / "bin").string() + ":/usr/bin:/bin",
                                         "SLURM_ARRAY_JOB_ID=41", "SLURM_ARRAY_TASK_ID=1"};
    std::vector<char*> env;
    for (auto& e : env_text) env.push_back(e.data());
    env.push_back(nullptr);
    std::string bash = "/bin/bash", path = script.string();
    char* argv[] = {bash.data(), path.data(), nullptr};
    pid_t pid = 0;
    EXPECT_EQ(posix_spawn(&pid, "/bin/bash", nullptr, nullptr, argv, env.data()), 0);
    if (warn) {
      for (int i = 0; i < 200 && !fs::exists(dir / "started"); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
      EXPECT_TRUE(fs::exists(dir / "started"));
      kill(pid, SIGUSR1);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string scontrol() const { return test::read_text(dir / "scontrol.txt"); }
};

TEST_F(ScriptRun, TheWarningIsPassedOnAndTheStoppedTaskRequeuesItself) {
  const std::string body = "trap 'exit 75' USR1\ntouch '" + (dir / "started").string() +
                           "'\nfor i in $(seq 200); do sleep 0.05; done\nexit 9";
  EXPECT_EQ(run(body, true), 75);
  EXPECT_EQ(test::read_text(dir / "task_args.txt"),
            "sweep task " + (dir / "sweep").string() + " run_b --areq /train/areq\n");
  EXPECT_EQ(scontrol(), "requeue 41_1\n");
}

TEST_F(ScriptRun, StoppedWithoutTheWarningIsNotRequeued) {
  EXPECT_EQ(run("exit 75", false), 75);  // e.g. scancel: Slurm ends the job
  EXPECT_EQ(scontrol(), "");
}

TEST_F(ScriptRun, FinishedIsNotRequeued) {
  EXPECT_EQ(run("exit 0", false), 0);
  EXPECT_EQ(scontrol(), "");
}

TEST_F(ScriptRun, AFailedAttemptIsRequeuedUntilTheRunIsMarkedFailed) {
  EXPECT_EQ(run("exit 74", false), 74);
  EXPECT_EQ(scontrol(), "requeue 41_1\n");
  test::write_text(dir / "sweep" / "run_b" / "FAILED", "exit 74\n");
  fs::remove(dir / "scontrol.txt");
  EXPECT_EQ(run("exit 74", false), 74);
  EXPECT_EQ(scontrol(), "");
}

}  // namespace
}  // namespace areq
