// Goal assignment: exact subset DP and insertion + local search (issue 5; see assignment.h).
#include "plan/assignment.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace areq {

namespace {

int32_t add_capped(int32_t a, int32_t b) { return std::min<int32_t>(kInfCost, a + b); }

// Distance from node `from` (a goal, or -1 for the agent's start) to goal `to`.
int32_t hop(const TourCosts& c, int agent, int from, int to) {
  return from < 0 ? c.from_start(agent, to) : c.leg(from, to);
}

void finish(const TourCosts& c, Assignment& a) {
  a.costs.assign(static_cast<size_t>(c.n_agents), 0);
  a.makespan = 0;
  a.total = 0;
  for (int i = 0; i < c.n_agents; ++i) {
    a.costs[i] = c.tour_cost(i, a.tours[i]);
    a.makespan = std::max(a.makespan, a.costs[i]);
    a.total += a.costs[i];
  }
}

}  // namespace

TourCosts TourCosts::from_table(const DistanceTable& table, const Grid& grid,
                                const std::vector<Cell>& agents) {
  TourCosts c;
  c.n_agents = static_cast<int>(agents.size());
  c.n_goals = table.n_goals();
  auto cost = [](int32_t d) { return d == kUnreachable ? kInfCost : d; };
  c.start.resize(static_cast<size_t>(c.n_agents) * c.n_goals);
  c.between.resize(static_cast<size_t>(c.n_goals) * c.n_goals);
  for (int a = 0; a < c.n_agents; ++a)
    for (int j = 0; j < c.n_goals; ++j)
      c.start[static_cast<size_t>(a) * c.n_goals + j] =
          cost(table.to_goal(grid.index(agents[a]), j));
  for (int i = 0; i < c.n_goals; ++i)
    for (int j = 0; j < c.n_goals; ++j)
      c.between[static_cast<size_t>(i) * c.n_goals + j] = cost(table.between(i, j));
  return c;
}

int32_t TourCosts::tour_cost(int agent, const std::vector<int>& tour) const {
  int32_t total = 0;
  int prev = -1;
  for (int j : tour) {
    total = add_capped(total, hop(*this, agent, prev, j));
    prev = j;
  }
  return total;
}

Assignment assign_exact(const TourCosts& c) {
  const int g = c.n_goals, n = c.n_agents;
  if (g > 20) {
    throw std::invalid_argument("assign_exact: " + std::to_string(g) +
                                " goals, expected at most 20 (2^g subsets)");
  }
  const uint32_t full = (1u << g) - 1;
  const size_t subsets = size_t{1} << g;
  // P[S][i]: the shortest path that starts at goal i (in S) and visits every goal of S.
  std::vector<int32_t> P(subsets * g, kInfCost);
  for (uint32_t S = 1; S <= full; ++S) {
    for (int i = 0; i < g; ++i) {
      if (!(S >> i & 1)) continue;
      const uint32_t rest = S & ~(1u << i);
      int32_t best = rest == 0 ? 0 : kInfCost;
      for (int j = 0; j < g && rest; ++j)
        if (rest >> j & 1) best = std::min(best, add_capped(c.leg(i, j), P[rest * g + j]));
      P[S * g + i] = best;
    }
  }
  // cost[a][S]: agent a's shortest open tour of S.
  std::vector<int32_t> cost(static_cast<size_t>(n) * subsets, kInfCost);
  for (int a = 0; a < n; ++a) {
    int32_t* ca = cost.data() + static_cast<size_t>(a) * subsets;
    ca[0] = 0;
    for (uint32_t S = 1; S <= full; ++S)
      for (int i = 0; i < g; ++i)
        if (S >> i & 1) ca[S] = std::min(ca[S], add_capped(c.from_start(a, i), P[S * g + i]));
  }
  // F[S]: the least makespan of the agents handled so far covering exactly S.
  std::vector<int32_t> F(subsets, kInfCost), next(subsets);
  F[0] = 0;
  for (int a = 0; a < n; ++a) {
    const int32_t* ca = cost.data() + static_cast<size_t>(a) * subsets;
    for (uint32_t S = 0; S <= full; ++S) {
      int32_t best = F[S];  // T = {} (agent a takes nothing)
      for (uint32_t T = S; T; T = (T - 1) & S) best = std::min(best, std::max(F[S ^ T], ca[T]));
      next[S] = best;
    }
    F.swap(next);
  }
  const int32_t M = F[full];
  // Among partitions with every tour <= M, the least total length; choice[a][S] = agent a's set.
  constexpr int64_t kInf64 = int64_t{1} << 60;
  std::vector<int64_t> G(subsets, kInf64), G_next(subsets);
  std::vector<uint32_t> choice(static_cast<size_t>(n) * subsets, 0);
  G[0] = 0;
  for (int a = 0; a < n; ++a) {
    const int32_t* ca = cost.data() + static_cast<size_t>(a) * subsets;
    uint32_t* ch = choice.data() + static_cast<size_t>(a) * subsets;
    for (uint32_t S = 0; S <= full; ++S) {
      int64_t best = G[S];
      uint32_t pick = 0;
      for (uint32_t T = S; T; T = (T - 1) & S) {
        if (ca[T] > M || G[S ^ T] >= kInf64) continue;
        const int64_t v = G[S ^ T] + ca[T];
        if (v < best) best = v, pick = T;
      }
      G_next[S] = best;
      ch[S] = pick;
    }
    G.swap(G_next);
  }
  Assignment out;
  out.tours.resize(static_cast<size_t>(n));
  uint32_t S = full;
  for (int a = n - 1; a >= 0; --a) {
    uint32_t T = choice[static_cast<size_t>(a) * subsets + S];
    S ^= T;
    // Walk the P table: the first goal minimises start + P, each next one leg + P.
    int prev = -1;
    while (T) {
      int pick = -1;
      int32_t best = kInfCost + 1;
      for (int j = 0; j < g; ++j) {
        if (!(T >> j & 1)) continue;
        const int32_t v = add_capped(hop(c, a, prev, j), P[T * g + j]);
        if (v < best) best = v, pick = j;
      }
      out.tours[a].push_back(pick);
      T &= ~(1u << pick);
      prev = pick;
    }
  }
  finish(c, out);
  out.optimal = out.makespan == M;
  return out;
}

int32_t reorder_tour_exactly(const TourCosts& c, int agent, std::vector<int>& goals) {
  const int k = static_cast<int>(goals.size());
  if (k <= 1 || k > 12) return c.tour_cost(agent, goals);
  const uint32_t full = (1u << k) - 1;
  // D[S][i]: from the start, visit S, end at local goal i.
  std::vector<int32_t> D((size_t{1} << k) * k, kInfCost);
  for (int i = 0; i < k; ++i) D[(1u << i) * k + i] = c.from_start(agent, goals[i]);
  for (uint32_t S = 1; S <= full; ++S)
    for (int i = 0; i < k; ++i) {
      if (!(S >> i & 1) || D[S * k + i] >= kInfCost) continue;
      for (int j = 0; j < k; ++j) {
        if (S >> j & 1) continue;
        int32_t& d = D[(S | 1u << j) * k + j];
        d = std::min(d, add_capped(D[S * k + i], c.leg(goals[i], goals[j])));
      }
    }
  int last = 0;
  for (int i = 1; i < k; ++i)
    if (D[full * k + i] < D[full * k + last]) last = i;
  const int32_t best = D[full * k + last];
  std::vector<int> order(static_cast<size_t>(k));
  uint32_t S = full;
  for (int pos = k - 1; pos >= 0; --pos) {
    order[pos] = goals[last];
    const uint32_t rest = S & ~(1u << last);
    if (rest) {
      int prev = -1;
      for (int i = 0; i < k; ++i) {
        if (!(rest >> i & 1)) continue;
        if (add_capped(D[rest * k + i], c.leg(goals[i], goals[last])) == D[S * k + last]) {
          prev = i;
          break;
        }
      }
      last = prev;
    }
    S = rest;
  }
  goals = order;
  return best;
}

namespace {

// Tours under local search: costs kept in step with the tours.
class TourState {
 public:
  TourState(const TourCosts& c) : c_(c), tours_(c.n_agents), cost_(c.n_agents, 0) {}

  const TourCosts& c_;
  std::vector<std::vector<int>> tours_;
  std::vector<int32_t> cost_;

  // Change in agent a's tour length when goal j is inserted before position p.
  int32_t insert_delta(int a, int j, size_t p) const {
    const auto& t = tours_[a];
    const int prev = p > 0 ? t[p - 1] : -1;
    int32_t d = hop(c_, a, prev, j);
    if (p < t.size()) d += c_.leg(j, t[p]) - hop(c_, a, prev, t[p]);
    return d;
  }
  // Change in agent a's tour length when the goal at position q is removed.
  int32_t remove_delta(int a, size_t q) const {
    const auto& t = tours_[a];
    const int prev = q > 0 ? t[q - 1] : -1;
    int32_t d = -hop(c_, a, prev, t[q]);
    if (q + 1 < t.size()) d += hop(c_, a, prev, t[q + 1]) - c_.leg(t[q], t[q + 1]);
    return d;
  }
  // Change when the goal at position q of agent a's tour is replaced by goal j.
  int32_t replace_delta(int a, size_t q, int j) const {
    const auto& t = tours_[a];
    const int prev = q > 0 ? t[q - 1] : -1;
    int32_t d = hop(c_, a, prev, j) - hop(c_, a, prev, t[q]);
    if (q + 1 < t.size()) d += c_.leg(j, t[q + 1]) - c_.leg(t[q], t[q + 1]);
    return d;
  }
  // (makespan, total) if agents a and b (b may equal a or be -1) had the given costs.
  std::pair<int32_t, int64_t> objective_with(int a, int32_t ca, int b, int32_t cb) const {
    int32_t m = 0;
    int64_t total = 0;
    for (int i = 0; i < c_.n_agents; ++i) {
      const int32_t ci = i == a ? ca : i == b ? cb : cost_[i];
      m = std::max(m, ci);
      total += ci;
    }
    return {m, total};
  }
  std::pair<int32_t, int64_t> objective() const { return objective_with(-1, 0, -1, 0); }
};

// Greedy min-max insertion: repeatedly insert the goal whose best insertion keeps the makespan
// lowest (then adds the least length).
void insert_greedily(TourState& s, int n_goals) {
  std::vector<uint8_t> placed(static_cast<size_t>(n_goals), 0);
  int32_t makespan = 0;
  for (int round = 0; round < n_goals; ++round) {
    int best_j = -1, best_a = -1;
    size_t best_p = 0;
    std::pair<int32_t, int32_t> best_key{kInfCost + 1, kInfCost + 1};
    for (int j = 0; j < n_goals; ++j) {
      if (placed[j]) continue;
      for (int a = 0; a < s.c_.n_agents; ++a)
        for (size_t p = 0; p <= s.tours_[a].size(); ++p) {
          const int32_t d = s.insert_delta(a, j, p);
          const std::pair<int32_t, int32_t> key{std::max(makespan, s.cost_[a] + d), d};
          if (key < best_key) best_key = key, best_j = j, best_a = a, best_p = p;
        }
    }
    s.tours_[best_a].insert(s.tours_[best_a].begin() + best_p, best_j);
    s.cost_[best_a] += best_key.second;
    makespan = std::max(makespan, s.cost_[best_a]);
    placed[best_j] = 1;
  }
}

// One pass of relocate and swap moves, first improvement; true when something improved.
bool improve_once(TourState& s) {
  bool improved = false;
  const int n = s.c_.n_agents;
  auto current = s.objective();
  auto reorder = [&](int a) { s.cost_[a] = reorder_tour_exactly(s.c_, a, s.tours_[a]); };
  // Relocate goal at (a, q) to (b, p).
  for (int a = 0; a < n; ++a) {
    for (size_t q = 0; q < s.tours_[a].size(); ++q) {
      const int j = s.tours_[a][q];
      const int32_t ra = s.remove_delta(a, q);
      for (int b = 0; b < n; ++b) {
        if (b == a) continue;
        for (size_t p = 0; p <= s.tours_[b].size(); ++p) {
          const int32_t cb = s.cost_[b] + s.insert_delta(b, j, p);
          const auto obj = s.objective_with(a, s.cost_[a] + ra, b, cb);
          if (obj < current) {
            s.tours_[a].erase(s.tours_[a].begin() + q);
            s.tours_[b].insert(s.tours_[b].begin() + p, j);
            s.cost_[a] += ra;
            s.cost_[b] = cb;
            reorder(a);
            reorder(b);
            current = s.objective();
            improved = true;
            goto next_goal;
          }
        }
      }
    next_goal:
      if (q >= s.tours_[a].size()) break;
    }
  }
  // Swap goal at (a, q) with goal at (b, r).
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (size_t q = 0; q < s.tours_[a].size(); ++q)
        for (size_t r = 0; r < s.tours_[b].size(); ++r) {
          const int ja = s.tours_[a][q], jb = s.tours_[b][r];
          const int32_t ca = s.cost_[a] + s.replace_delta(a, q, jb);
          const int32_t cb = s.cost_[b] + s.replace_delta(b, r, ja);
          const auto obj = s.objective_with(a, ca, b, cb);
          if (obj < current) {
            s.tours_[a][q] = jb;
            s.tours_[b][r] = ja;
            s.cost_[a] = ca;
            s.cost_[b] = cb;
            reorder(a);
            reorder(b);
            current = s.objective();
            improved = true;
          }
        }
  return improved;
}

}  // namespace

Assignment assign_heuristic(const TourCosts& c, const AssignmentOptions& options) {
  TourState s(c);
  insert_greedily(s, c.n_goals);
  for (int a = 0; a < c.n_agents; ++a) s.cost_[a] = reorder_tour_exactly(c, a, s.tours_[a]);
  for (int pass = 0; pass < options.local_search_passes; ++pass)
    if (!improve_once(s)) break;
  Assignment out;
  out.tours = s.tours_;
  finish(c, out);
  return out;
}

Assignment assign_goals(const TourCosts& c, const AssignmentOptions& options) {
  int64_t work = c.n_agents;
  for (int i = 0; i < c.n_goals && work <= options.exact_max_work; ++i) work *= 3;
  if (c.n_goals <= options.exact_max_goals && work <= options.exact_max_work)
    return assign_exact(c);
  return assign_heuristic(c, options);
}

}  // namespace areq
