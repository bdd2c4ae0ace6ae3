// Reference solvers played through GapEnv (see solver.h).
#include "plan/solver.h"

#include <chrono>
#include <ctime>
#include <stdexcept>

#include "plan/greedy.h"
#include "plan/test_episodes.h"

namespace areq {

namespace {
using Clock = std::chrono::steady_clock;

// Wall and thread CPU time of a stretch of work, added to an episode's totals.
class SolveTimer {
 public:
  SolveTimer() : wall_(Clock::now()), cpu_(cpu_ms()) {}
  void add_to(SolvedEpisode& e) const {
    e.solve_ms += std::chrono::duration<double, std::milli>(Clock::now() - wall_).count();
    e.solve_cpu_ms += cpu_ms() - cpu_;
  }

 private:
  static double cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  }
  Clock::time_point wall_;
  double cpu_;
};

void account(SolvedEpisode& e, const StepResult& r) {
  e.episode_return += r.reward;
  e.goals_found += r.goals_collected;
  e.collisions += r.collisions;
}
}  // namespace

SolverKind parse_solver(const std::string& name) {
  if (name == "plan") return SolverKind::kPlanner;
  if (name == "greedy") return SolverKind::kGreedy;
  throw std::invalid_argument("--solver '" + name + "' is unknown, expected one of: plan, greedy");
}

const char* solver_name(SolverKind kind) {
  return kind == SolverKind::kPlanner ? "plan" : "greedy";
}

SolvedEpisode play_planner(GapEnv& env, const PlannerOptions& options, EpisodeRecorder* recorder) {
  SolvedEpisode e;
  e.seed = env.episode_seed();
  if (recorder) recorder->start(env);
  const int n = env.spec().n_agents;
  std::vector<int> goal_ids;  // the plan's goal k is the env's goal goal_ids[k]
  Plan plan;
  int plan_t0 = 0;
  auto make_plan = [&] {
    std::vector<Cell> goals;
    goal_ids.clear();
    for (int k = 0; k < env.spec().n_goals; ++k)
      if (!env.goal_collected()[k]) goals.push_back(env.goal_cells()[k]), goal_ids.push_back(k);
    const SolveTimer timer;
    plan = plan_paths(env.grid(), env.agent_cells(), goals, options);
    timer.add_to(e);
    plan_t0 = env.t();
  };
  make_plan();
  e.makespan = plan.complete ? plan.makespan : -1;
  e.tour_bound = plan.tour_bound;
  e.lower_bound = plan.lower_bound;
  e.bound_exact = plan.bound_exact;
  e.orders_tried = plan.orders_tried;
  for (const auto& tour : plan.assignment.tours) {
    e.tours.emplace_back();
    for (int k : tour) e.tours.back().push_back(goal_ids[k]);
  }
  std::vector<int32_t> actions(static_cast<size_t>(n));
  while (!env.done()) {
    const int tau = env.t() - plan_t0;
    for (int a = 0; a < n; ++a) actions[a] = plan.action(env.grid(), a, tau);
    const StepResult r = env.step(actions.data());
    account(e, r);
    if (recorder) recorder->add_step(env, r);
    // The env must have done exactly what the plan says; if not, plan again from here.
    bool diverged = false;
    for (int a = 0; a < n && !diverged; ++a) {
      const auto& p = plan.paths[a];
      const int want = p[std::min<size_t>(static_cast<size_t>(tau) + 1, p.size() - 1)];
      diverged = env.grid().index(env.agent_cells()[a]) != want;
    }
    if (diverged && !env.done()) {
      ++e.replans;
      make_plan();
    }
  }
  e.length = env.t();
  e.success = env.goals_remaining() == 0;
  return e;
}

SolvedEpisode play_greedy(GapEnv& env, EpisodeRecorder* recorder) {
  SolvedEpisode e;
  e.seed = env.episode_seed();
  if (recorder) recorder->start(env);
  std::vector<int32_t> actions(static_cast<size_t>(env.spec().n_agents));
  while (!env.done()) {
    const SolveTimer timer;
    greedy_actions(env, actions.data());
    timer.add_to(e);
    const StepResult r = env.step(actions.data());
    account(e, r);
    if (recorder) recorder->add_step(env, r);
  }
  e.length = env.t();
  e.success = env.goals_remaining() == 0;
  e.makespan = e.success ? e.length : -1;
  return e;
}

std::vector<SolvedEpisode> solve_test_episodes(const ScenarioConfig& config, const SolveRun& run,
                                               std::vector<EpisodeRecord>* records) {
  if (run.episodes < 1)
    throw std::invalid_argument("episodes = " + std::to_string(run.episodes) + ", expected >= 1");
  GapEnv env(config);
  std::vector<SolvedEpisode> out;
  for (int j = 0; j < run.episodes; ++j) {
    env.reset(test_episode_seed(run.seed, j));
    EpisodeRecorder recorder;
    EpisodeRecorder* rec = records ? &recorder : nullptr;
    out.push_back(run.solver == SolverKind::kPlanner ? play_planner(env, run.planner, rec)
                                                     : play_greedy(env, rec));
    if (records) records->push_back(recorder.record());
  }
  return out;
}

}  // namespace areq
