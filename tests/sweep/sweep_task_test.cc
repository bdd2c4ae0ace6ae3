// A sweep task and the run-folder state it leaves (sweep/sweep_task.h, sweep/run_folder.h,
// DESIGN §9): start / resume / skip decisions, DONE, the FAILED rule (exit 3 at once, the same
// failure twice, or kMaxFailedAttempts), signal forwarding to train, and `sweep status`'s
// classification of hand-made run folders. `areq train` is played by small shell scripts.
#include "sweep/sweep_task.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "common/files.h"
#include "env/scenario.h"
#include "sweep/run_folder.h"
#include "sweep/sweep_store.h"
#include "viz/run_metrics.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

struct TaskFixture : ::testing::Test {
  fs::path dir;
  SweepRun run;
  void SetUp() override {
    dir = test::fresh_test_dir("areq_sweep_task_");
    run.name = "areq__seed0";
    run.preset = "areq";
    run.seed = 0;
    run.scenario = "small";
    run.overrides = {"torch_threads=1", "t_max=800"};
    run.t_max = 800;
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path run_dir() const { return dir / run.name; }
  // A fake `areq` whose `train` runs BODY (bash; "$@" are the arguments after "train").
  std::string fake_areq(const std::string& body) {
    const fs::path p = dir / "fake_areq.sh";
    test::write_text(p, "#!/bin/bash\nshift\necho \"$@\" >> '" + (dir / "calls.txt").string() +
                            "'\n" + body + "\n");
    fs::permissions(p, fs::perms::owner_all);
    return p.string();
  }
  // A fake `areq` whose `train` runs TRAIN and whose `eval` runs EVAL (the csv path is its last
  // argument, "${@: -1}"); calls.txt gets "SUBCOMMAND ARGS".
  std::string fake_areq_with_eval(const std::string& train, const std::string& eval) {
    const fs::path p = dir / "fake_areq.sh";
    test::write_text(p, "#!/bin/bash\necho \"$@\" >> '" + (dir / "calls.txt").string() +
                            "'\nif [ \"$1\" = eval ]; then\n" + eval + "\nelse\n" + train +
                            "\nfi\n");
    fs::permissions(p, fs::perms::owner_all);
    return p.string();
  }
  int task(const std::string& areq, std::string* printed = nullptr, int64_t eval_episodes = 0) {
    TaskOptions o;
    o.sweep_dir = dir.string();
    o.run = run;
    o.areq = areq;
    o.host = "testhost";
    o.eval_episodes = eval_episodes;
    std::ostringstream out;
    const int code = run_task(o, out);
    if (printed) *printed = out.str();
    return code;
  }
  std::string calls() const { return test::read_text(dir / "calls.txt"); }
};

TEST(TrainCommand, StartAndResume) {
  SweepRun r;
  r.preset = "areq";
  r.seed = 2;
  r.scenario = "small";
  r.overrides = {"torch_threads=1", "t_max=800", "blas_threads=1"};
  EXPECT_EQ(
      train_command(r, "/s/areq__seed2", "/bin/areq", false),
      (std::vector<std::string>{"/bin/areq", "train", "--config", "areq", "--seed", "2", "--out",
                                "/s/areq__seed2", "--scenario", "small", "--set", "torch_threads=1",
                                "--set", "t_max=800", "--set", "blas_threads=1"}));
  EXPECT_EQ(train_command(r, "/s/areq__seed2", "/bin/areq", true),
            (std::vector<std::string>{"/bin/areq", "train", "--resume", "/s/areq__seed2", "--set",
                                      "torch_threads=1", "--set", "blas_threads=1"}));
}

TEST_F(TaskFixture, SuccessWritesDoneAndIsSkippedAfterwards) {
  const std::string areq = fake_areq("echo training; echo '{\"run\": 1}'; exit 0");
  std::string out;
  EXPECT_EQ(task(areq, &out), 0);
  EXPECT_NE(out.find("start: " + run_dir().string()), std::string::npos);
  EXPECT_NE(out.find("finished: " + run_dir().string()), std::string::npos);
  EXPECT_TRUE(fs::exists(run_dir() / kDoneMarker));
  EXPECT_FALSE(fs::exists(run_dir() / kRunningMarker));
  EXPECT_EQ(calls(), "--config areq --seed 0 --out " + run_dir().string() +
                         " --scenario small --set torch_threads=1 --set t_max=800\n");
  const std::vector<Attempt> a = read_attempts(run_dir().string());
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].action, "start");
  EXPECT_EQ(a[0].exit_code, 0);
  EXPECT_EQ(a[0].last_line, "{\"run\": 1}");
  EXPECT_EQ(a[0].host, "testhost");
  // The log holds the attempt's header and train's output.
  const std::string log = test::read_text(log_path_of(dir.string(), run.name));
  EXPECT_NE(log.find("=== areq sweep: start areq__seed0"), std::string::npos);
  EXPECT_NE(log.find("training\n"), std::string::npos);

  EXPECT_EQ(task(areq, &out), 0);
  EXPECT_EQ(out, "done already: " + run_dir().string() + "\n");
  EXPECT_EQ(read_attempts(run_dir().string()).size(), 1u);  // train not started again
}

TEST_F(TaskFixture, ResumesFromACheckpointAndStartsAgainWithoutOne) {
  // A first attempt that leaves a run folder without a checkpoint and stops.
  fs::create_directories(run_dir());
  test::write_text(run_dir() / "config.yaml", "name: areq\n");
  test::write_text(run_dir() / "metrics.csv", "t_env\n0\n");
  const std::string areq = fake_areq("exit 75");
  std::string out;
  EXPECT_EQ(task(areq, &out), 75);
  EXPECT_NE(out.find("stopped: "), std::string::npos);
  // No checkpoint: the folder was cleared and train started from scratch.
  EXPECT_FALSE(fs::exists(run_dir() / "config.yaml"));
  EXPECT_FALSE(fs::exists(run_dir() / "metrics.csv"));
  EXPECT_FALSE(fs::exists(run_dir() / kFailedMarker));
  EXPECT_NE(calls().find("--config areq"), std::string::npos);

  // With a complete checkpoint (trainer_state.json) the next attempt resumes the newest one;
  // a checkpoint folder without it is incomplete and ignored.
  fs::create_directories(run_dir() / "checkpoints" / "400");
  test::write_text(run_dir() / "checkpoints" / "400" / "trainer_state.json", "{}");
  fs::create_directories(run_dir() / "checkpoints" / "800");
  test::write_text(run_dir() / "checkpoints" / "400" / "kept", "");
  EXPECT_EQ(newest_checkpoint(run_dir().string()), 400);
  fs::remove(dir / "calls.txt");
  EXPECT_EQ(task(fake_areq("exit 0"), &out), 0);
  EXPECT_NE(out.find("start: " + run_dir().string() + " (resume from the checkpoint at t_env 400)"),
            std::string::npos);
  EXPECT_EQ(calls(), "--resume " + run_dir().string() + " --set torch_threads=1\n");
  EXPECT_TRUE(fs::exists(run_dir() / "checkpoints" / "400" / "kept"));
  const std::vector<Attempt> a = read_attempts(run_dir().string());
  ASSERT_EQ(a.size(), 2u);  // the record survived the clearing
  EXPECT_EQ(a[0].exit_code, 75);
  EXPECT_EQ(a[1].action, "resume");
}

TEST_F(TaskFixture, TheSameFailureTwiceMarksTheRunFailed) {
  const std::string areq = fake_areq("echo 'areq: error: disk full' >&2; exit 74");
  std::string out;
  EXPECT_EQ(task(areq, &out), 74);
  EXPECT_NE(out.find("failed: " + run_dir().string() + " (exit 74: areq: error: disk full"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(run_dir() / kFailedMarker));
  EXPECT_EQ(task(areq, &out), 74);
  EXPECT_NE(out.find("FAILED: "), std::string::npos);
  const std::string marker = test::read_text(run_dir() / kFailedMarker);
  EXPECT_EQ(marker, "exit 74, the same failure twice (exit 74): areq: error: disk full\nlog: " +
                        log_path_of(dir.string(), run.name) + "\n");
  // Not retried: the next task only reports it.
  EXPECT_EQ(task(areq, &out), 1);
  EXPECT_NE(out.find("failed already: "), std::string::npos);
  EXPECT_EQ(read_attempts(run_dir().string()).size(), 2u);
  const RunStatus s = classify_run(run_dir().string(), "testhost", [](int64_t) { return false; });
  EXPECT_EQ(s.phase, RunPhase::kFailed);
  EXPECT_EQ(s.detail, "exit 74, the same failure twice (exit 74): areq: error: disk full");
  EXPECT_EQ(s.log, log_path_of(dir.string(), run.name));
}

TEST_F(TaskFixture, DivergedFailsAtOnce) {
  std::string out;
  EXPECT_EQ(task(fake_areq("echo 'areq: error: non-finite loss at update 7'; exit 3"), &out), 3);
  EXPECT_EQ(test::read_text(run_dir() / kFailedMarker).substr(0, 40),
            std::string("exit 3, diverged (exit 3): areq: error: non-finite loss at update 7")
                .substr(0, 40));
}

// eval_episodes: after train, every checkpoint on N test episodes into RUN/eval_N.csv; the run
// is complete only then. A trained run without the file gets only the evaluation; a signal
// leaves it to the next task; a failed evaluation marks the run FAILED.
TEST_F(TaskFixture, EvalEpisodesEvaluatesEveryCheckpointAfterTraining) {
  const std::string csv = (run_dir() / "eval_8.csv").string();
  const std::string areq =
      fake_areq_with_eval("exit 0", "echo t_env > \"${@: -1}\"; echo evaluated; exit 0");
  std::string out;
  EXPECT_EQ(task(areq, &out, 8), 0);
  EXPECT_NE(out.find("finished: " + run_dir().string()), std::string::npos);
  EXPECT_NE(out.find("evaluated: " + run_dir().string()), std::string::npos);
  EXPECT_EQ(calls(), "train --config areq --seed 0 --out " + run_dir().string() +
                         " --scenario small --set torch_threads=1 --set t_max=800\n"
                         "eval --run " +
                         run_dir().string() + " --episodes 8 --all-checkpoints --csv " + csv +
                         "\n");
  EXPECT_TRUE(fs::exists(csv));
  EXPECT_TRUE(run_complete(run_dir().string(), 8));
  EXPECT_FALSE(fs::exists(run_dir() / kRunningMarker));
  EXPECT_NE(test::read_text(log_path_of(dir.string(), run.name)).find("evaluated\n"),
            std::string::npos);
  EXPECT_EQ(task(areq, &out, 8), 0);
  EXPECT_EQ(out, "done already: " + run_dir().string() + "\n");

  // Trained (DONE) without the file: only the evaluation runs.
  fs::remove(csv);
  fs::remove(dir / "calls.txt");
  EXPECT_FALSE(run_complete(run_dir().string(), 8));
  EXPECT_TRUE(run_complete(run_dir().string(), 0));
  EXPECT_EQ(classify_run(
                run_dir().string(), "testhost", [](int64_t) { return false; }, 8)
                .phase,
            RunPhase::kWaiting);
  EXPECT_EQ(task(areq, &out, 8), 0);
  EXPECT_EQ(calls().substr(0, 5), "eval ");
  EXPECT_EQ(calls().find("train"), std::string::npos);
  EXPECT_TRUE(fs::exists(csv));
}

TEST_F(TaskFixture, AStoppedEvaluationIsLeftToTheNextTaskAFailedOneMarksTheRunFailed) {
  std::string out;
  EXPECT_EQ(task(fake_areq_with_eval("exit 0", "exit 75"), &out, 8), 75);
  EXPECT_NE(out.find("stopped: " + run_dir().string()), std::string::npos);
  EXPECT_FALSE(fs::exists(run_dir() / kFailedMarker));
  EXPECT_FALSE(run_complete(run_dir().string(), 8));
  EXPECT_EQ(
      task(fake_areq_with_eval("exit 0", "echo 'areq: error: no checkpoint' >&2; exit 2"), &out, 8),
      2);
  EXPECT_NE(out.find("FAILED: " + run_dir().string() + " (the evaluation, exit 2"),
            std::string::npos);
  EXPECT_NE(test::read_text(run_dir() / kFailedMarker).find("the evaluation failed"),
            std::string::npos);
  EXPECT_EQ(classify_run(
                run_dir().string(), "testhost", [](int64_t) { return false; }, 8)
                .phase,
            RunPhase::kFailed);
  EXPECT_EQ(task(fake_areq_with_eval("exit 0", "exit 0"), &out, 8), 1);
  EXPECT_NE(out.find("failed already"), std::string::npos);
}

TEST(FailureVerdict, Rules) {
  auto att = [](int code, const std::string& line) {
    Attempt a;
    a.exit_code = code;
    a.last_line = line;
    return a;
  };
  EXPECT_EQ(failure_verdict({att(2, "x")}), "");
  EXPECT_EQ(failure_verdict({att(2, "x"), att(2, "x")}), "the same failure twice (exit 2)");
  EXPECT_EQ(failure_verdict({att(2, "x"), att(2, "y")}), "");
  EXPECT_EQ(failure_verdict({att(2, "x"), att(137, "x")}), "");
  // Stops and successes between failures do not count; the two failures still match.
  EXPECT_EQ(failure_verdict({att(2, "x"), att(75, "stopped"), att(2, "x")}),
            "the same failure twice (exit 2)");
  EXPECT_EQ(failure_verdict({att(2, "a"), att(2, "b"), att(2, "c")}), "3 failed attempts");
  EXPECT_EQ(failure_verdict({att(3, "nan")}), "diverged (exit 3)");
  EXPECT_EQ(failure_verdict({att(75, "stopped")}), "");
}

TEST_F(TaskFixture, ASignalIsForwardedToTrain) {
  // train: waits for SIGUSR1 and then "checkpoints" and exits 75, as `areq train` does.
  const fs::path started = dir / "started";
  const std::string areq =
      fake_areq("trap 'echo checkpoint written; exit 75' USR1\ntouch '" + started.string() +
                "'\nfor i in $(seq 100); do sleep 0.1; done\nexit 9");
  std::thread signaller([&] {
    for (int i = 0; i < 100 && !fs::exists(started); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    kill(getpid(), SIGUSR1);
  });
  std::string out;
  const int code = task(areq, &out);
  signaller.join();
  EXPECT_EQ(code, 75);
  const std::vector<Attempt> a = read_attempts(run_dir().string());
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].last_line, "checkpoint written");
  EXPECT_FALSE(fs::exists(run_dir() / kRunningMarker));
  EXPECT_FALSE(fs::exists(run_dir() / kFailedMarker));
}

TEST_F(TaskFixture, ALiveTaskElsewhereIsNotStartedTwice) {
  fs::create_directories(run_dir());
  test::write_text(run_dir() / kRunningMarker,
                   "{\"host\": \"othernode\", \"pid\": 12, \"slurm_job\": \"5_1\"}\n");
  std::string out;
  EXPECT_EQ(task(fake_areq("exit 0"), &out), 0);
  EXPECT_NE(out.find("running elsewhere: " + run_dir().string() +
                     " (host othernode pid 12, slurm job 5_1"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "calls.txt"));
  // A marker of this host whose process is gone is stale: the run starts.
  test::write_text(run_dir() / kRunningMarker,
                   "{\"host\": \"testhost\", \"pid\": 2147483000, \"slurm_job\": \"\"}\n");
  EXPECT_EQ(task(fake_areq("exit 0"), &out), 0);
  EXPECT_TRUE(fs::exists(run_dir() / kDoneMarker));
}

// `sweep status` from hand-made folders.
struct StatusFixture : TaskFixture {
  RunStatus status_of(const std::string& name, std::function<bool(int64_t)> alive) {
    return classify_run((dir / name).string(), "thishost", alive);
  }
  void make(const std::string& name, const std::string& metrics) {
    fs::create_directories(dir / name);
    if (!metrics.empty()) test::write_text(dir / name / "metrics.csv", metrics);
  }
};

const char* const kMetrics =
    "t_env,episodes,test_success_rate,loss\n0,0,0.25,\n400,8,0.5,1.5\n600,12,,1.25\n";

TEST_F(StatusFixture, ClassifiesEachState) {
  const auto alive = [](int64_t pid) { return pid == 4242; };
  make("done", kMetrics);
  test::write_text(dir / "done" / kDoneMarker, "12\n");
  RunStatus s = status_of("done", alive);
  EXPECT_EQ(s.phase, RunPhase::kDone);
  EXPECT_EQ(s.t_env, 600);
  EXPECT_DOUBLE_EQ(s.test_success, 0.5);  // the last row with a test value
  EXPECT_EQ(s.eval_success, -1);          // no evaluation asked for

  // With a sweep's evaluation: done once eval_512.csv is there, with its last row's success.
  make("evaluated", kMetrics);
  test::write_text(dir / "evaluated" / kDoneMarker, "12\n");
  s = classify_run((dir / "evaluated").string(), "thishost", alive, 512);
  EXPECT_EQ(s.phase, RunPhase::kWaiting);
  EXPECT_NE(s.detail.find("evaluation of its checkpoints is pending"), std::string::npos);
  test::write_text(dir / "evaluated" / "eval_512.csv",
                   "t_env,test_episodes,test_success_rate\n400,512,0.375\n600,512,0.4375\n");
  s = classify_run((dir / "evaluated").string(), "thishost", alive, 512);
  EXPECT_EQ(s.phase, RunPhase::kDone);
  EXPECT_DOUBLE_EQ(s.test_success, 0.5);
  EXPECT_DOUBLE_EQ(s.eval_success, 0.4375);

  make("running", kMetrics);
  test::write_text(dir / "running" / kRunningMarker,
                   "{\"host\": \"thishost\", \"pid\": 4242, \"slurm_job\": \"9_3\"}");
  s = status_of("running", alive);
  EXPECT_EQ(s.phase, RunPhase::kRunning);
  EXPECT_EQ(s.t_env, 600);
  EXPECT_EQ(s.where, "host thishost pid 4242, slurm job 9_3");
  EXPECT_EQ(s.env_steps_per_s, -1);  // kMetrics has no wall_time_s

  make("timed", "t_env,test_success_rate,wall_time_s\n0,0,0\n1000,,10\n3000,0.5,20\n");
  test::write_text(dir / "timed" / kRunningMarker, "{\"host\": \"thishost\", \"pid\": 4242}");
  s = status_of("timed", alive);
  EXPECT_EQ(s.phase, RunPhase::kRunning);
  EXPECT_DOUBLE_EQ(s.env_steps_per_s, 150.0);  // (3000 - 0) / (20 - 0): fewer rows than the span

  make("stale", "t_env,test_success_rate\n0,0.125\n");
  test::write_text(dir / "stale" / kRunningMarker, "{\"host\": \"thishost\", \"pid\": 17}");
  fs::create_directories(dir / "stale" / "checkpoints" / "0");
  test::write_text(dir / "stale" / "checkpoints" / "0" / "trainer_state.json", "{}");
  s = status_of("stale", alive);
  EXPECT_EQ(s.phase, RunPhase::kWaiting);
  EXPECT_EQ(s.checkpoint_t_env, 0);
  EXPECT_NE(s.detail.find("stale RUNNING marker (pid 17 is gone)"), std::string::npos);

  make("remote", "");
  test::write_text(dir / "remote" / kRunningMarker, "{\"host\": \"node7\", \"pid\": 17}");
  s = status_of("remote", alive);
  EXPECT_EQ(s.phase, RunPhase::kRunning);
  EXPECT_EQ(s.t_env, -1);
  EXPECT_EQ(s.test_success, -1);

  make("failed", "");
  test::write_text(dir / "failed" / kFailedMarker, "exit 2, 3 failed attempts: bad\nlog: /x.log\n");
  s = status_of("failed", alive);
  EXPECT_EQ(s.phase, RunPhase::kFailed);
  EXPECT_EQ(s.detail, "exit 2, 3 failed attempts: bad");
  EXPECT_EQ(s.log, "/x.log");

  s = status_of("not_there", alive);
  EXPECT_EQ(s.phase, RunPhase::kWaiting);
  EXPECT_EQ(s.checkpoint_t_env, -1);
  EXPECT_EQ(s.t_env, -1);
}

TEST_F(StatusFixture, RecentRateSpansTheLastRows) {
  make("r", "t_env,wall_time_s\n0,0\n1000,10\n3000,20\n5000,40\n");
  const RunMetrics m = read_run((dir / "r").string());
  EXPECT_DOUBLE_EQ(recent_env_steps_per_s(m, 1), 100.0);          // (5000 - 3000) / (40 - 20)
  EXPECT_DOUBLE_EQ(recent_env_steps_per_s(m, 2), 4000.0 / 30.0);  // from the 1000 row
  EXPECT_DOUBLE_EQ(recent_env_steps_per_s(m, 3), 125.0);          // from the first row
  EXPECT_DOUBLE_EQ(recent_env_steps_per_s(m, 10), 125.0);         // the span is cut at the first

  auto rate_of = [&](const std::string& name, const std::string& metrics) {
    make(name, metrics);
    return recent_env_steps_per_s(read_run((dir / name).string()));
  };
  EXPECT_EQ(rate_of("no_wall", "t_env,loss\n0,1\n100,2\n"), -1);
  EXPECT_EQ(rate_of("one_row", "t_env,wall_time_s\n100,5\n"), -1);
  EXPECT_EQ(rate_of("empty_wall", "t_env,wall_time_s\n0,0\n100,\n"), -1);
  EXPECT_EQ(rate_of("no_time", "t_env,wall_time_s\n0,7\n100,7\n"), -1);
}

TEST(LastLine, SkipsBlankEnds) {
  EXPECT_EQ(last_line("a\nb\n\n  \n"), "b");
  EXPECT_EQ(last_line("only"), "only");
  EXPECT_EQ(last_line("\n\n"), "");
  EXPECT_EQ(last_line("x\r\n"), "x");
}

TEST(SweepStore, RoundTripAndMergeConflicts) {
  SweepFile a;
  a.name = "fig3";
  a.scale = "smoke";
  SweepRun r;
  r.name = "areq__seed0";
  r.preset = "areq";
  r.overrides = {"t_max=800"};
  r.t_max = 800;
  a.runs = {r};
  a.figures = {{"f.png", "(a) {scale}", {"areq"}, {{"areq", "AREQ"}}}};
  a.eval_episodes = 512;
  a.claims = {{"areq beats qplex", "higher", "areq", {"qplex", "areq_vdn"}, true}};
  const SweepFile back = parse_sweep_json(sweep_json_text(a), "x");
  EXPECT_EQ(sweep_json_text(back), sweep_json_text(a));
  EXPECT_EQ(back.eval_episodes, 512);
  // A sweep.json written before eval_episodes existed reads as 0.
  nlohmann::json old = nlohmann::json::parse(sweep_json_text(a));
  old.erase("eval_episodes");
  EXPECT_EQ(parse_sweep_json(old.dump(), "old").eval_episodes, 0);
  ASSERT_EQ(back.claims.size(), 1u);
  EXPECT_EQ(back.claims[0].than, (std::vector<std::string>{"qplex", "areq_vdn"}));
  EXPECT_TRUE(back.claims[0].same_steps);
  old.erase("claims");  // and one written before claims existed has none
  EXPECT_TRUE(parse_sweep_json(old.dump(), "old").claims.empty());
  EXPECT_EQ(back.figures[0].labels[0].second, "AREQ");

  SweepFile more = a;
  more.runs[0].name = "areq__seed1";
  more.runs[0].seed = 1;
  const SweepFile merged = merge_sweep(a, more);
  ASSERT_EQ(merged.runs.size(), 2u);
  EXPECT_EQ(merged.runs[1].name, "areq__seed1");
  EXPECT_EQ(merge_sweep(a, a).runs.size(), 1u);

  SweepFile other = a;
  other.runs[0].t_max = 900;
  try {
    merge_sweep(a, other);
    FAIL() << "a changed run was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("already has a run areq__seed0 with other settings "
                                         "(preset areq, seed 0, t_max 800"),
              std::string::npos)
        << e.what();
  }
  // Threads and device may change between invocations (as on resume); the entry takes the
  // latest ones, and any other setting still counts as a different run.
  SweepFile threads = a;
  threads.runs[0].overrides = {"torch_threads=1", "blas_threads=0", "t_max=800"};
  const SweepFile rethreaded = merge_sweep(a, threads);
  ASSERT_EQ(rethreaded.runs.size(), 1u);
  EXPECT_EQ(rethreaded.runs[0].overrides, threads.runs[0].overrides);
  SweepFile threads_and_more = threads;
  threads_and_more.runs[0].overrides.push_back("lr=0.001");
  EXPECT_THROW(merge_sweep(a, threads_and_more), ConfigError);
  EXPECT_THROW(parse_sweep_json("{\"name\": 1}", "s.json"), ConfigError);
  // A damaged number is named, not cast (a float cast out of an integer's range is undefined).
  nlohmann::json damaged = nlohmann::json::parse(sweep_json_text(a));
  damaged["runs"][0]["seed"] = 1e300;
  try {
    parse_sweep_json(damaged.dump(), "s.json");
    FAIL() << "a seed of 1e300 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("s.json: not a sweep description ('seed' is 1e+300"),
              std::string::npos)
        << e.what();
  }
  // Run and figure names are paths under the sweep folder: one that leaves it is refused.
  for (const char* name : {"..", "../x", "/tmp/x", ""}) {
    nlohmann::json escaping = nlohmann::json::parse(sweep_json_text(a));
    escaping["runs"][0]["name"] = name;
    try {
      parse_sweep_json(escaping.dump(), "s.json");
      ADD_FAILURE() << "a run named '" << name << "' was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("'name' is \"" + std::string(name) +
                                           "\", expected a file name inside the sweep folder"),
                std::string::npos)
          << e.what();
    }
  }
  nlohmann::json figure_out = nlohmann::json::parse(sweep_json_text(a));
  figure_out["figures"][0]["file"] = "../f.png";
  EXPECT_THROW(parse_sweep_json(figure_out.dump(), "s.json"), ConfigError);
  EXPECT_THROW(find_run(a, "qplex__seed0"), ConfigError);
}

}  // namespace
}  // namespace areq
