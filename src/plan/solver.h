// Reference solvers played through the environment: the centralized planner or the
// greedy heuristic acts in a GapEnv, so the env's own rules judge every move, and the episodes
// are the learners' test episodes (test_episodes.h). Metrics are eval's (run/episode_runner.h
// RoundSummary, `test_` keys) plus the solvers' own: makespan, tour bound, solve time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "env/episode_record.h"
#include "env/gap_env.h"
#include "plan/planner.h"

namespace areq {

enum class SolverKind { kPlanner, kGreedy };

// "plan" or "greedy"; anything else is an error listing both.
SolverKind parse_solver(const std::string& name);
const char* solver_name(SolverKind kind);

struct SolvedEpisode {
  uint64_t seed = 0;
  double episode_return = 0;
  int goals_found = 0;
  bool success = false;  // every goal collected within episode_limit
  int length = 0;
  int collisions = 0;
  // Planner: the first plan's makespan, whatever episode_limit says (-1 when the plan is
  // incomplete). Greedy: the episode length when it succeeds, else -1.
  int32_t makespan = -1;
  int32_t tour_bound = -1;   // planner: the assignment's makespan
  int32_t lower_bound = -1;  // planner: no solver collects every goal sooner (Plan::lower_bound)
  bool bound_exact = false;  // planner: lower_bound is the exact optimum of the assignment
  int orders_tried = 0;      // planner: priority orders tried (first plan)
  std::vector<std::vector<int>> tours;  // planner: the first plan's goal ids per agent
  int replans = 0;                      // planner: re-plans because the env diverged from the plan
  double solve_ms = 0;      // wall time spent choosing actions (planning, or every greedy step)
  double solve_cpu_ms = 0;  // the same as the thread's CPU time (robust on a busy machine)
};

// Plays the env's current episode (after reset or reset_to) to its end with the planner.
SolvedEpisode play_planner(GapEnv& env, const PlannerOptions& options, EpisodeRecorder* recorder);
// Plays the env's current episode to its end with the greedy heuristic.
SolvedEpisode play_greedy(GapEnv& env, EpisodeRecorder* recorder);

struct SolveRun {
  SolverKind solver = SolverKind::kPlanner;
  PlannerOptions planner;
  uint64_t seed = 0;  // the run seed whose test episodes are played
  int episodes = 32;
};

// Plays test episodes 0..episodes-1 of `seed` (test_episode_seed); records them when asked.
std::vector<SolvedEpisode> solve_test_episodes(const ScenarioConfig& config, const SolveRun& run,
                                               std::vector<EpisodeRecord>* records);

}  // namespace areq
