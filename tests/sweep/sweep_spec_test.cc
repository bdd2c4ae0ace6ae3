// The sweep's run list (sweep/sweep_spec.h, DESIGN §9): expansion of presets x seeds x grid,
// resolved t_max, run folder names, and sweep-file parsing with its errors.
#include "sweep/sweep_spec.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "common/files.h"
#include "env/scenario.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("areq_sweep_spec_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SweepSpec, ExpandsSeedsThenPresetsWithResolvedBudgets) {
  SweepSpec spec;
  spec.presets = {"areq", "areq_wo_re_utd1"};
  spec.seeds = {0, 1};
  spec.overrides = {"test_interval=5000"};
  const std::vector<SweepRun> runs = expand_sweep(spec, {"torch_threads=1", "blas_threads=1"});
  ASSERT_EQ(runs.size(), 4u);
  // Seed-major order: every preset's seed 0 first.
  EXPECT_EQ(runs[0].name, "areq__seed0");
  EXPECT_EQ(runs[1].name, "areq_wo_re_utd1__seed0");
  EXPECT_EQ(runs[2].name, "areq__seed1");
  EXPECT_EQ(runs[3].name, "areq_wo_re_utd1__seed1");
  EXPECT_EQ(runs[2].seed, 1);
  // t_max from the presets (configs/areq.yaml 1.5M, configs/areq_wo_re_utd1.yaml 6M).
  EXPECT_EQ(runs[0].t_max, 1500000);
  EXPECT_EQ(runs[1].t_max, 6000000);
  // Thread settings first, so that an explicit --set of them wins.
  EXPECT_EQ(runs[0].overrides,
            (std::vector<std::string>{"torch_threads=1", "blas_threads=1", "test_interval=5000"}));
  EXPECT_EQ(runs[0].scenario, "");
}

TEST(SweepSpec, PerPresetOverridesAndGridMakeTheirOwnFolders) {
  SweepSpec spec;
  spec.presets = {"areq", "qplex"};
  spec.seeds = {3};
  spec.overrides = {"t_max=800"};
  spec.preset_overrides = {{"qplex", {"t_max=1600"}}};
  spec.grid = {{"lr", {"0.001", "0.0005"}}, {"state_parts", {"[map]"}}};
  const std::vector<SweepRun> runs = expand_sweep(spec, {});
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].name, "areq__lr-0.001__state_parts-_map___seed3");
  EXPECT_EQ(runs[1].name, "areq__lr-0.0005__state_parts-_map___seed3");
  EXPECT_EQ(runs[2].name, "qplex__lr-0.001__state_parts-_map___seed3");
  EXPECT_EQ(runs[0].t_max, 800);
  EXPECT_EQ(runs[2].t_max, 1600);
  EXPECT_EQ(runs[3].overrides, (std::vector<std::string>{"t_max=800", "t_max=1600", "lr=0.0005",
                                                         "state_parts=[map]"}));
}

TEST(SweepSpec, BadRunsAreNamed) {
  SweepSpec spec;
  spec.presets = {"areq", "no_such_preset"};
  spec.seeds = {0};
  EXPECT_NE(error_of([&] { expand_sweep(spec, {}); })
                .find("run no_such_preset__seed0: unknown "
                      "preset 'no_such_preset'"),
            std::string::npos);
  spec.presets = {"areq"};
  spec.overrides = {"no_such_key=1"};
  EXPECT_NE(error_of([&] { expand_sweep(spec, {}); }).find("unknown key 'no_such_key'"),
            std::string::npos);
  spec.overrides = {};
  spec.presets = {"areq", "areq"};
  EXPECT_NE(error_of([&] { expand_sweep(spec, {}); }).find("share the folder 'areq__seed0'"),
            std::string::npos);
  spec.presets = {"areq"};
  spec.preset_overrides = {{"qplex", {"t_max=5"}}};
  EXPECT_NE(error_of([&] { expand_sweep(spec, {}); }).find("'qplex', which is not one of"),
            std::string::npos);
}

TEST(SweepSpec, Fig3FileAtEachScale) {
  const std::string path = find_sweep_file("fig3");
  SweepSpec smoke = load_sweep_file(path, "smoke");
  EXPECT_EQ(smoke.name, "fig3");
  EXPECT_EQ(smoke.scale, "smoke");
  EXPECT_EQ(smoke.presets,
            (std::vector<std::string>{"areq", "areq_wo_atten", "areq_wo_sgeo", "areq_wo_re",
                                      "areq_wo_re_utd1", "qplex", "areq_vdn"}));
  EXPECT_EQ(smoke.seeds, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(smoke.scenario, "small");
  ASSERT_EQ(smoke.figures.size(), 3u);
  EXPECT_EQ(smoke.figures[1].file, "fig3b_utd.png");
  EXPECT_EQ(smoke.figures[1].title, "(b) UTD ({scale})");
  EXPECT_EQ(smoke.figures[1].presets,
            (std::vector<std::string>{"areq", "areq_wo_re", "areq_wo_re_utd1"}));
  ASSERT_EQ(smoke.figures[2].labels.size(), 1u);
  EXPECT_EQ(smoke.figures[2].labels[0].second, "QMIX (areq_wo_re)");
  smoke.seeds = {0};
  const std::vector<SweepRun> runs = expand_sweep(smoke, {});
  ASSERT_EQ(runs.size(), 7u);
  EXPECT_EQ(runs[0].t_max, 800);
  EXPECT_EQ(runs[4].name, "areq_wo_re_utd1__seed0");
  EXPECT_EQ(runs[4].t_max, 1600);

  // The default scale is quick: 150k, 600k for UTD 1; paper: the presets' 1.5M and 6M.
  SweepSpec quick = load_sweep_file(path, "");
  EXPECT_EQ(quick.scale, "quick");
  quick.seeds = {0};
  const std::vector<SweepRun> q = expand_sweep(quick, {});
  EXPECT_EQ(q[0].t_max, 150000);
  EXPECT_EQ(q[4].t_max, 600000);
  SweepSpec paper = load_sweep_file(path, "paper");
  paper.seeds = {0};
  const std::vector<SweepRun> p = expand_sweep(paper, {});
  EXPECT_EQ(p[0].t_max, 1500000);
  EXPECT_EQ(p[4].t_max, 6000000);
  // Only the paper scale evaluates every checkpoint on 512 test episodes (the curves of record).
  EXPECT_EQ(paper.eval_episodes, 512);
  EXPECT_EQ(quick.eval_episodes, 0);
  EXPECT_EQ(smoke.eval_episodes, 0);
  EXPECT_EQ(eval_file_name(512), "eval_512.csv");
  // The paper's claims (§6.1, §6.2), the UTD-1 runs compared at the env steps areq ends at.
  ASSERT_EQ(paper.claims.size(), 5u);
  EXPECT_EQ(paper.claims[0].kind, "higher");
  EXPECT_EQ(paper.claims[0].preset, "areq");
  EXPECT_EQ(paper.claims[0].than, (std::vector<std::string>{"areq_wo_atten"}));
  EXPECT_EQ(paper.claims[1].kind, "steadier");
  EXPECT_EQ(paper.claims[2].than, (std::vector<std::string>{"areq_wo_re", "areq_wo_re_utd1"}));
  EXPECT_TRUE(paper.claims[2].same_steps);
  EXPECT_FALSE(paper.claims[0].same_steps);
  EXPECT_EQ(paper.claims[3].than, (std::vector<std::string>{"qplex", "areq_vdn"}));
}

TEST(SweepSpec, FileErrorsNameTheFileKeyAndValue) {
  const fs::path dir = temp_dir("errors");
  const fs::path f = dir / "s.yaml";
  auto err = [&](const std::string& text, const std::string& scale = "") {
    test::write_text(f, text);
    return error_of([&] { load_sweep_file(f.string(), scale); });
  };
  EXPECT_NE(err("presets: [areq]\neval_episodes: -4\n")
                .find("eval_episodes is -4, expected an integer >= 0"),
            std::string::npos);
  test::write_text(f, "presets: [areq]\nscales: {big: {eval_episodes: 64}}\n");
  EXPECT_EQ(load_sweep_file(f.string(), "big").eval_episodes, 64);
  EXPECT_NE(err("presets: [areq]\nseed: 3\n").find(f.string() + ": unknown key 'seed'"),
            std::string::npos);
  EXPECT_NE(err("seeds: 2\n").find("needs presets"), std::string::npos);
  EXPECT_NE(err("presets: [areq]\nseeds: 0\n").find("seeds = 0 is invalid"), std::string::npos);
  EXPECT_NE(err("presets: [areq]\nseeds: 10000000000\n")
                .find("seeds = 10000000000 is invalid: expected a count in [1, 10000]"),
            std::string::npos);
  EXPECT_NE(err("presets: [areq]\nseeds: [0, -1]\n").find("seeds: -1 is invalid"),
            std::string::npos);
  const std::string scaled = "presets: [areq]\nscales:\n  a: {set: {t_max: 5}}\n  b: {}\n";
  EXPECT_NE(err(scaled).find("choose a scale (--scale): one of [a, b]"), std::string::npos);
  EXPECT_NE(err(scaled, "c").find("unknown scale 'c' (scales: [a, b])"), std::string::npos);
  EXPECT_NE(err("presets: [areq]\nscales:\n  a: {sets: {}}\n", "a")
                .find("scales.a: unknown key "
                      "'sets'"),
            std::string::npos);
  EXPECT_NE(err("presets: [areq]\ngrid: {lr: 0.1}\n")
                .find("grid.lr = 0.1: expected a non-empty "
                      "list"),
            std::string::npos);
  EXPECT_NE(err("presets: [areq]\nfigures:\n  - {file: a/b.png, presets: [areq]}\n")
                .find("file = a/b.png is invalid"),
            std::string::npos);
  EXPECT_NE(err("presets: [areq\n").find(f.string() + ":"), std::string::npos);
  EXPECT_NE(err("presets: [areq, qplex]\nclaims:\n  - {claim: x, higher: areq, than: [vdn]}\n")
                .find("claims[0].than = vdn is not a run group of the sweep: expected one of "
                      "[areq, qplex]"),
            std::string::npos);
  EXPECT_NE(err("presets: [areq, qplex]\nclaims:\n"
                "  - {claim: x, higher: areq, steadier: areq, than: [qplex]}\n")
                .find("claims[0]: needs claim, than, and one of higher or steadier"),
            std::string::npos);
  EXPECT_NE(err("presets: [areq, qplex]\nclaims:\n  - {claim: x, higher: areq, than: [qplex], "
                "same_steps: 3}\n")
                .find("same_steps"),
            std::string::npos);
  // A grid sweep's groups: PRESET__KEY-VALUE.
  test::write_text(f,
                   "presets: [areq, qplex]\nclaims:\n"
                   "  - {claim: x, steadier: areq__env.size-12, than: [qplex__env.size-12]}\n");
  EXPECT_EQ(load_sweep_file(f.string(), "").claims.at(0).preset, "areq__env.size-12");
  EXPECT_NE(
      error_of([] { find_sweep_file("no_such_sweep"); }).find("unknown sweep 'no_such_sweep'"),
      std::string::npos);
  // A name longer than the file system allows gives the same errors, naming it.
  const std::string too_long(300, 's');
  EXPECT_NE(error_of([&] { find_sweep_file(too_long); }).find("unknown sweep '" + too_long + "'"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              find_sweep_file(too_long + ".yaml");
            }).find("cannot open sweep file '" + too_long + ".yaml'"),
            std::string::npos);
  // The list of known sweeps names fig3.
  EXPECT_NE(error_of([] { find_sweep_file("no_such_sweep"); }).find("fig3"), std::string::npos);

  // A scale-less file: seeds as a list, the name from the file name, overrides in order.
  test::write_text(f, "presets: [areq]\nseeds: [4, 7]\nset: {t_max: 9, test_interval: 3}\n");
  const SweepSpec s = load_sweep_file(f.string(), "");
  EXPECT_EQ(s.name, "s");
  EXPECT_EQ(s.seeds, (std::vector<int64_t>{4, 7}));
  EXPECT_EQ(s.overrides, (std::vector<std::string>{"t_max=9", "test_interval=3"}));
  fs::remove_all(dir);
}

TEST(SweepSpec, ResumeKeepsOnlyTheResumeSafeOverrides) {
  EXPECT_TRUE(is_resume_override("torch_threads=2"));
  EXPECT_TRUE(is_resume_override("blas_threads=1"));
  EXPECT_TRUE(is_resume_override("device=cuda"));
  EXPECT_FALSE(is_resume_override("t_max=800"));
  EXPECT_FALSE(is_resume_override("lr=0.1"));
  EXPECT_FALSE(is_resume_override("torch_threads"));
}

}  // namespace
}  // namespace areq
