// Centralized planner: assignment, prioritized space-time A*, re-ordering.
#include "plan/planner.h"

#include <algorithm>
#include <memory>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>

#include "env/rng.h"
#include "plan/distance_table.h"
#include "plan/space_time_astar.h"

namespace areq {

int32_t Plan::action(const Grid& grid, int agent, int t) const {
  const auto& p = paths[agent];
  if (t + 1 >= static_cast<int>(p.size())) return 0;
  const Cell a = grid.cell(p[t]), b = grid.cell(p[t + 1]);
  if (b.row == a.row - 1) return 1;
  if (b.row == a.row + 1) return 2;
  if (b.col == a.col - 1) return 3;
  if (b.col == a.col + 1) return 4;
  return 0;
}

int Plan::length() const {
  int len = 0;
  for (const auto& p : paths) len = std::max(len, static_cast<int>(p.size()) - 1);
  return len;
}

namespace {

struct Attempt {
  std::vector<std::vector<int>> paths;
  int failed_agent = -1;  // the agent that found no path, or -1
  int32_t makespan = kInfCost;
  int critical_agent = -1;  // the agent that first visits the last goal
  int64_t total = 0;        // sum of path lengths
};

// First-visit time of every goal over the given paths; kInfCost where unvisited.
void first_visits(const std::vector<std::vector<int>>& paths, const std::vector<int>& goal_at,
                  int n_goals, std::vector<int32_t>& when, std::vector<int>& who) {
  when.assign(static_cast<size_t>(n_goals), kInfCost);
  who.assign(static_cast<size_t>(n_goals), -1);
  for (size_t a = 0; a < paths.size(); ++a)
    for (size_t t = 0; t < paths[a].size(); ++t) {
      const int k = goal_at[paths[a][t]];
      if (k >= 0 && static_cast<int32_t>(t) < when[k])
        when[k] = static_cast<int32_t>(t), who[k] = a;
    }
}

class PriorityPlanner {
 public:
  PriorityPlanner(const Grid& grid, const std::vector<Cell>& agents, const std::vector<Cell>& goals,
                  const DistanceTable& table, const Assignment& assignment, int horizon)
      : grid_(grid),
        agents_(agents),
        table_(table),
        assignment_(assignment),
        reservations_(grid.num_cells(), horizon),
        search_(grid, horizon),
        goal_at_(static_cast<size_t>(grid.num_cells()), -1) {
    for (size_t k = 0; k < goals.size(); ++k) goal_at_[grid.index(goals[k])] = static_cast<int>(k);
  }

  Attempt run(const std::vector<int>& order, int32_t target) {
    Attempt out;
    const int n = static_cast<int>(agents_.size()), g = table_.n_goals();
    out.paths.assign(static_cast<size_t>(n), {});
    reservations_.clear();
    std::vector<int32_t> when(static_cast<size_t>(g), kInfCost);
    std::vector<int> segment;
    for (int a : order) {
      std::vector<int>& path = out.paths[a];
      path.assign(1, grid_.index(agents_[a]));
      for (int k : assignment_.tours[a]) {
        // Collected by an agent planned earlier, soon enough: skip it.
        if (when[k] <= target) continue;
        const int t0 = static_cast<int>(path.size()) - 1;
        if (!search_.to_goal(reservations_, path.back(), t0, table_.goal_cell(k), table_.field(k),
                             segment)) {
          out.failed_agent = a;
          return out;
        }
        path.insert(path.end(), segment.begin() + 1, segment.end());
      }
      const int t0 = static_cast<int>(path.size()) - 1;
      if (!search_.to_parking(reservations_, path.back(), t0, segment)) {
        out.failed_agent = a;
        return out;
      }
      path.insert(path.end(), segment.begin() + 1, segment.end());
      reservations_.reserve(a, path);
      for (size_t t = 0; t < path.size(); ++t) {
        const int k = goal_at_[path[t]];
        if (k >= 0) when[k] = std::min<int32_t>(when[k], static_cast<int32_t>(t));
      }
      out.total += static_cast<int64_t>(path.size()) - 1;
    }
    std::vector<int> who;
    first_visits(out.paths, goal_at_, g, when, who);
    out.makespan = 0;
    for (int k = 0; k < g; ++k)
      if (when[k] > out.makespan) out.makespan = when[k], out.critical_agent = who[k];
    return out;
  }

  const std::vector<int>& goal_at() const { return goal_at_; }

 private:
  const Grid& grid_;
  const std::vector<Cell>& agents_;
  const DistanceTable& table_;
  const Assignment& assignment_;
  ReservationTable reservations_;
  SpaceTimeAStar search_;
  std::vector<int> goal_at_;
};

}  // namespace

Plan plan_paths(const Grid& grid, const std::vector<Cell>& agents, const std::vector<Cell>& goals,
                const PlannerOptions& options) {
  if (options.max_orders < 1)
    throw std::invalid_argument("max_orders = " + std::to_string(options.max_orders) +
                                ", expected >= 1");
  const int n = static_cast<int>(agents.size());
  // Only goals some agent can reach take part.
  const DistanceTable all(grid, goals);
  std::vector<int> reachable;
  for (int k = 0; k < all.n_goals(); ++k)
    for (int a = 0; a < n; ++a)
      if (all.to_goal(grid.index(agents[a]), k) != kUnreachable) {
        reachable.push_back(k);
        break;
      }
  std::vector<Cell> used_goals;
  for (int k : reachable) used_goals.push_back(goals[k]);
  // Usually every goal is reachable and the first table serves.
  std::unique_ptr<DistanceTable> fewer;
  if (used_goals.size() != goals.size()) fewer = std::make_unique<DistanceTable>(grid, used_goals);
  const DistanceTable& table = fewer ? *fewer : all;
  const TourCosts costs = TourCosts::from_table(table, grid, agents);

  Plan plan;
  Assignment local = assign_goals(costs, options.assignment);
  plan.tour_bound = local.makespan;
  plan.bound_exact = local.optimal;
  plan.lower_bound = local.optimal ? local.makespan : assignment_lower_bound(costs);
  // First order: the longest tours first (they have no slack), ties by agent id.
  std::vector<int> first_order(static_cast<size_t>(n));
  std::iota(first_order.begin(), first_order.end(), 0);
  std::stable_sort(first_order.begin(), first_order.end(),
                   [&](int a, int b) { return local.costs[a] > local.costs[b]; });
  Attempt best;
  bool have_best = false;
  int horizon =
      options.horizon > 0 ? options.horizon : 2 * local.makespan + grid.rows() + grid.cols();
  for (int widen = 0; !have_best && widen < (options.horizon > 0 ? 1 : 3); ++widen, horizon *= 2) {
    PriorityPlanner planner(grid, agents, used_goals, table, local, horizon);
    std::vector<int> order = first_order;
    std::set<std::vector<int>> tried;
    Rng shuffle(0x6f72646572ULL);  // "order": a fixed stream, so plans are deterministic
    for (int round = 0; round < options.max_orders; ++round) {
      // An order seen before would give the same paths: try a random one instead.
      for (int retry = 0; !tried.insert(order).second && retry < 8; ++retry)
        for (int i = n - 1; i > 0; --i) std::swap(order[i], order[shuffle.below(i + 1)]);
      Attempt attempt = planner.run(order, local.makespan);
      ++plan.orders_tried;
      const bool ok = attempt.failed_agent < 0;
      if (ok && (!have_best || attempt.makespan < best.makespan ||
                 (attempt.makespan == best.makespan && attempt.total < best.total))) {
        best = attempt;
        have_best = true;
      }
      if (ok && attempt.makespan <= local.makespan) break;  // as good as the tours allow
      // The agent that failed, or that collected the last goal, goes first next time.
      const int front = ok ? attempt.critical_agent : attempt.failed_agent;
      auto it = std::find(order.begin(), order.end(), front);
      if (it != order.end()) std::rotate(order.begin(), it, it + 1);
    }
  }
  // Map the local goal ids back to the caller's.
  plan.assignment = local;
  for (auto& tour : plan.assignment.tours)
    for (int& k : tour) k = reachable[k];
  if (!have_best) {
    // No order found paths for everyone: every agent stays (an empty plan).
    plan.paths.assign(static_cast<size_t>(n), {});
    for (int a = 0; a < n; ++a) plan.paths[a].push_back(grid.index(agents[a]));
    plan.complete = goals.empty();
    plan.makespan = goals.empty() ? 0 : -1;
    return plan;
  }
  plan.paths = std::move(best.paths);
  plan.complete = reachable.size() == goals.size() && best.makespan < kInfCost;
  plan.makespan = plan.complete ? best.makespan : -1;
  return plan;
}

}  // namespace areq
