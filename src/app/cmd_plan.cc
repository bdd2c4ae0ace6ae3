// `areq plan`: the reference solvers — the centralized planner (`--solver plan`) or the
// greedy heuristic (`--solver greedy`) — on the learners' test episodes (plan/test_episodes.h),
// through the environment's own rules. Prints one JSON line with eval's metric keys plus the
// solvers' (makespan, tour bound, solve time); --record writes episode records (DESIGN §2).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/stop_signal.h"
#include "config/run_config.h"
#include "env/episode_record.h"
#include "plan/solver.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

struct PlanOptions {
  std::string config;  // preset; "" = configs/default.yaml alone
  std::string scenario;
  std::vector<std::string> overrides;  // scenario keys
  std::string run;
  long long seed = -1;
  int episodes = -1;
  std::string solver = "plan";
  std::string record;
  int max_orders = 16;
  int exact_max_goals = 12;
  int lns_iterations = 30;
  bool verbose = false;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

int run_plan(const PlanOptions& opt) {
  RunConfig config;
  if (!opt.run.empty()) {
    if (!opt.config.empty() || !opt.scenario.empty() || !opt.overrides.empty() || opt.seed >= 0)
      throw ConfigError(
          "--run takes the scenario, seed and test_nepisode from the run's config.yaml; drop "
          "--config, --scenario, --set and --seed");
    config = load_run_folder_config(opt.run);
  } else {
    ConfigRequest request;
    request.preset = opt.config;
    request.scenario = opt.scenario;
    for (const auto& o : opt.overrides) request.overrides.push_back("env." + o);
    if (opt.seed >= 0) request.overrides.push_back("seed=" + std::to_string(opt.seed));
    config = load_run_config(request);
  }
  SolveRun run;
  run.solver = parse_solver(opt.solver);
  run.seed = config.seed;
  run.episodes = opt.episodes > 0 ? opt.episodes : config.test_nepisode;
  if (run.episodes < 1)
    throw ConfigError("test_nepisode = " + std::to_string(config.test_nepisode) +
                      " and no --episodes: nothing to play, expected --episodes N with N >= 1");
  run.planner.max_orders = opt.max_orders;
  run.planner.assignment.exact_max_goals = opt.exact_max_goals;
  run.planner.assignment.lns_iterations = opt.lns_iterations;

  std::vector<EpisodeRecord> records;
  std::unique_ptr<JsonlWriter> writer;  // opened first: an unwritable path fails before solving
  if (!opt.record.empty()) writer = std::make_unique<JsonlWriter>(opt.record);
  install_stop_handlers();
  const std::vector<SolvedEpisode> eps =
      solve_test_episodes(config.env, run, writer ? &records : nullptr);
  throw_if_stop_requested(writer ? opt.record + " not written" : std::string("nothing written"));
  if (writer) {
    for (const auto& r : records) writer->write_line(to_json_line(r));
    writer->close();
  }

  std::vector<double> ret, goals, success, length, collisions, solve_ms, solve_cpu_ms, makespan,
      bound, lower;
  int exact = 0, optimal = 0, replans = 0;
  for (size_t j = 0; j < eps.size(); ++j) {
    const SolvedEpisode& e = eps[j];
    ret.push_back(e.episode_return);
    goals.push_back(e.goals_found);
    success.push_back(e.success ? 1.0 : 0.0);
    length.push_back(e.length);
    collisions.push_back(e.collisions);
    solve_ms.push_back(e.solve_ms);
    solve_cpu_ms.push_back(e.solve_cpu_ms);
    if (e.makespan >= 0) makespan.push_back(e.makespan);
    if (e.tour_bound >= 0) bound.push_back(e.tour_bound);
    if (e.lower_bound >= 0) lower.push_back(e.lower_bound);
    exact += e.bound_exact;
    optimal += e.makespan >= 0 && e.makespan == e.lower_bound;
    replans += e.replans;
    if (opt.verbose) {
      std::cerr << nlohmann::json({{"episode", j},
                                   {"seed", e.seed},
                                   {"goals_found", e.goals_found},
                                   {"success", e.success},
                                   {"length", e.length},
                                   {"collisions", e.collisions},
                                   {"return", e.episode_return},
                                   {"makespan", e.makespan},
                                   {"tour_bound", e.tour_bound},
                                   {"lower_bound", e.lower_bound},
                                   {"bound_exact", e.bound_exact},
                                   {"orders_tried", e.orders_tried},
                                   {"tours", e.tours},
                                   {"replans", e.replans},
                                   {"solve_ms", e.solve_ms},
                                   {"solve_cpu_ms", e.solve_cpu_ms}})
                       .dump()
                << "\n";
    }
  }
  const double n = static_cast<double>(eps.size());
  nlohmann::json out = {
      {"solver", solver_name(run.solver)},
      {"scenario", config.env.name},
      {"seed", config.seed},
      {"episodes", eps.size()},
      {"episode_limit", config.env.episode_limit},
      {"test_goals_found_mean", mean(goals)},
      {"test_success_rate", mean(success)},
      {"test_return_mean", mean(ret)},
      {"test_ep_length_mean", mean(length)},
      {"test_collisions_mean", mean(collisions)},
      {"makespan_episodes", makespan.size()},
      {"makespan_mean", mean(makespan)},
      {"makespan_median", median(makespan)},
      {"solve_ms_median", median(solve_ms)},
      {"solve_ms_mean", mean(solve_ms)},
      {"solve_ms_max", *std::max_element(solve_ms.begin(), solve_ms.end())},
      {"solve_cpu_ms_median", median(solve_cpu_ms)},
      {"solve_cpu_ms_max", *std::max_element(solve_cpu_ms.begin(), solve_cpu_ms.end())}};
  if (run.solver == SolverKind::kPlanner) {
    out["tour_bound_mean"] = mean(bound);
    out["lower_bound_mean"] = mean(lower);
    out["bound_exact_rate"] = exact / n;
    out["optimal_rate"] = optimal / n;  // makespan equals a proven lower bound
    out["replans"] = replans;
  }
  std::cout << out.dump() << "\n";
  return 0;
}

}  // namespace

Command add_plan_command(CLI::App& app) {
  auto opt = std::make_shared<PlanOptions>();
  CLI::App* sub = app.add_subcommand(
      "plan", "Reference solvers (centralized planner, greedy heuristic) on the test episodes");
  sub->add_option("--solver", opt->solver, "plan (centralized planner) or greedy")
      ->capture_default_str();
  sub->add_option("--config", opt->config,
                  "Preset whose scenario, seed and test_nepisode to use (default: "
                  "configs/default.yaml alone)");
  sub->add_option("--scenario", opt->scenario, "Scenario name or YAML file (overrides the preset)");
  sub->add_option("--set", opt->overrides, "Override a scenario key: key=value (repeatable)");
  sub->add_option("--seed", opt->seed,
                  "Run seed whose test episodes are played (default: the config's seed, 0)")
      ->check(CLI::Range(0LL, std::numeric_limits<long long>::max()));
  sub->add_option("--episodes", opt->episodes,
                  "Test episodes 0..N-1 (default: the config's test_nepisode, 32)")
      ->check(CLI::Range(1, 100000000));
  sub->add_option("--run", opt->run,
                  "Take scenario, seed and test_nepisode from this run folder's config.yaml");
  sub->add_option("--record", opt->record, "Write the episodes as episode records (.jsonl)");
  sub->add_option("--max-orders", opt->max_orders, "Planner: priority orders tried per plan")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub->add_option("--exact-max-goals", opt->exact_max_goals,
                  "Planner: exact assignment up to this many goals (else insertion + local search)")
      ->capture_default_str()
      ->check(CLI::Range(0, 16));
  sub->add_option("--lns-iterations", opt->lns_iterations,
                  "Planner: large-neighbourhood rounds of the heuristic assignment")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  sub->add_flag("--verbose", opt->verbose, "One JSON line per episode on stderr");
  return [opt] { return run_plan(*opt); };
}

}  // namespace areq
