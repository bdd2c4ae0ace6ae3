// Goal assignment: exact subset DP and insertion + local search (see assignment.h).
#include "plan/assignment.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "env/rng.h"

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

// The heuristic's objective, compared lexicographically: the makespan, how many tours are that
// long (so that shortening one of several longest tours counts as progress), the total length.
struct Objective {
  int32_t makespan = 0;
  int at_makespan = 0;
  int64_t total = 0;
  bool operator<(const Objective& o) const {
    if (makespan != o.makespan) return makespan < o.makespan;
    if (at_makespan != o.at_makespan) return at_makespan < o.at_makespan;
    return total < o.total;
  }
  bool operator<=(const Objective& o) const { return !(o < *this); }
};

Objective objective_of(const std::vector<int32_t>& costs) {
  Objective o;
  for (int32_t ci : costs) {
    if (ci > o.makespan) {
      o.makespan = ci;
      o.at_makespan = 1;
    } else if (ci == o.makespan) {
      ++o.at_makespan;
    }
    o.total += ci;
  }
  return o;
}

// Tours under local search: costs kept in step with the tours.
class TourState {
 public:
  explicit TourState(const TourCosts& c) : tours_(c.n_agents), cost_(c.n_agents, 0), cp_(&c) {}

  const TourCosts& c() const { return *cp_; }

  // Change in agent a's tour length when goal j is inserted before position p.
  int32_t insert_delta(int a, int j, size_t p) const {
    const auto& t = tours_[a];
    const int prev = p > 0 ? t[p - 1] : -1;
    int32_t d = hop(c(), a, prev, j);
    if (p < t.size()) d += c().leg(j, t[p]) - hop(c(), a, prev, t[p]);
    return d;
  }
  // Change in agent a's tour length when the goal at position q is removed.
  int32_t remove_delta(int a, size_t q) const {
    const auto& t = tours_[a];
    const int prev = q > 0 ? t[q - 1] : -1;
    int32_t d = -hop(c(), a, prev, t[q]);
    if (q + 1 < t.size()) d += hop(c(), a, prev, t[q + 1]) - c().leg(t[q], t[q + 1]);
    return d;
  }
  // Change when the goal at position q of agent a's tour is replaced by goal j.
  int32_t replace_delta(int a, size_t q, int j) const {
    const auto& t = tours_[a];
    const int prev = q > 0 ? t[q - 1] : -1;
    int32_t d = hop(c(), a, prev, j) - hop(c(), a, prev, t[q]);
    if (q + 1 < t.size()) d += c().leg(j, t[q + 1]) - c().leg(t[q], t[q + 1]);
    return d;
  }
  Objective objective() const { return objective_of(cost_); }
  void reorder(int a) { cost_[a] = reorder_tour_exactly(c(), a, tours_[a]); }

  std::vector<std::vector<int>> tours_;
  std::vector<int32_t> cost_;

 private:
  const TourCosts* cp_;
};

// Greedy min-max insertion of `goals`: repeatedly insert the goal whose best insertion keeps
// the makespan lowest (then adds the least length).
void insert_greedily(TourState& s, std::vector<int> goals) {
  int32_t makespan = 0;
  for (int32_t c : s.cost_) makespan = std::max(makespan, c);
  while (!goals.empty()) {
    size_t best_i = 0;
    int best_a = -1;
    size_t best_p = 0;
    std::pair<int32_t, int32_t> best_key{kInfCost + 1, kInfCost + 1};
    for (size_t i = 0; i < goals.size(); ++i) {
      for (int a = 0; a < s.c().n_agents; ++a)
        for (size_t p = 0; p <= s.tours_[a].size(); ++p) {
          const int32_t d = s.insert_delta(a, goals[i], p);
          const std::pair<int32_t, int32_t> key{std::max(makespan, s.cost_[a] + d), d};
          if (key < best_key) best_key = key, best_i = i, best_a = a, best_p = p;
        }
    }
    s.tours_[best_a].insert(s.tours_[best_a].begin() + best_p, goals[best_i]);
    s.cost_[best_a] += best_key.second;
    makespan = std::max(makespan, s.cost_[best_a]);
    goals.erase(goals.begin() + best_i);
  }
}

// Whether changing agent a's cost ca_old -> ca and agent b's cb_old -> cb (a != b) improves on
// `cur`, the objective before the change; O(1).
bool improves(const Objective& cur, int32_t ca_old, int32_t ca, int32_t cb_old, int32_t cb) {
  if (std::max(ca, cb) > cur.makespan) return false;
  const int at = cur.at_makespan - (ca_old == cur.makespan) - (cb_old == cur.makespan) +
                 (ca == cur.makespan) + (cb == cur.makespan);
  if (at == 0) return true;  // the makespan drops
  if (at != cur.at_makespan) return at < cur.at_makespan;
  return ca + cb < ca_old + cb_old;
}

// One pass of relocate and swap moves, first improvement; true when something improved.
bool improve_once(TourState& s) {
  bool improved = false;
  const int n = s.c().n_agents;
  Objective current = s.objective();
  // Relocate the goal at (a, q) to before position p of b's tour.
  for (int a = 0; a < n; ++a) {
    for (size_t q = 0; q < s.tours_[a].size(); ++q) {
      const int j = s.tours_[a][q];
      const int32_t ca = s.cost_[a] + s.remove_delta(a, q);
      bool moved = false;
      for (int b = 0; b < n && !moved; ++b) {
        if (b == a) continue;
        for (size_t p = 0; p <= s.tours_[b].size(); ++p) {
          const int32_t cb = s.cost_[b] + s.insert_delta(b, j, p);
          if (improves(current, s.cost_[a], ca, s.cost_[b], cb)) {
            s.tours_[a].erase(s.tours_[a].begin() + q);
            s.tours_[b].insert(s.tours_[b].begin() + p, j);
            s.cost_[a] = ca;
            s.cost_[b] = cb;
            s.reorder(a);
            s.reorder(b);
            current = s.objective();
            improved = moved = true;
            break;
          }
        }
      }
      if (moved) --q;  // position q now holds the next goal (size_t wraps back to 0 fine)
    }
  }
  // Swap the goal at (a, q) with the goal at (b, r).
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (size_t q = 0; q < s.tours_[a].size(); ++q)
        for (size_t r = 0; r < s.tours_[b].size(); ++r) {
          const int ja = s.tours_[a][q], jb = s.tours_[b][r];
          const int32_t ca = s.cost_[a] + s.replace_delta(a, q, jb);
          const int32_t cb = s.cost_[b] + s.replace_delta(b, r, ja);
          if (improves(current, s.cost_[a], ca, s.cost_[b], cb)) {
            s.tours_[a][q] = jb;
            s.tours_[b][r] = ja;
            s.cost_[a] = ca;
            s.cost_[b] = cb;
            s.reorder(a);
            s.reorder(b);
            current = s.objective();
            improved = true;
          }
        }
  return improved;
}

// How close agent b's tour comes to agent a's (starts and goals), in BFS steps.
int32_t tour_gap(const TourState& s, int a, int b) {
  const TourCosts& c = s.c();
  int32_t d = kInfCost;
  for (int j : s.tours_[b]) d = std::min(d, c.from_start(a, j));
  for (int i : s.tours_[a]) {
    d = std::min(d, c.from_start(b, i));
    for (int j : s.tours_[b]) d = std::min(d, c.leg(i, j));
  }
  return d;
}

// The exact optimum (assign_exact) of the pooled goals of `group`: new tours for its agents.
struct GroupSplit {
  std::vector<std::vector<int>> tours;  // per group member
  std::vector<int32_t> costs;
};

GroupSplit split_exactly(const TourState& s, const std::vector<int>& group) {
  const TourCosts& c = s.c();
  std::vector<int> pool;
  for (int b : group) pool.insert(pool.end(), s.tours_[b].begin(), s.tours_[b].end());
  TourCosts sub;
  sub.n_agents = static_cast<int>(group.size());
  sub.n_goals = static_cast<int>(pool.size());
  for (int b : group)
    for (int j : pool) sub.start.push_back(c.from_start(b, j));
  for (int i : pool)
    for (int j : pool) sub.between.push_back(c.leg(i, j));
  const Assignment solved = assign_exact(sub);
  GroupSplit out;
  out.costs = solved.costs;
  for (const auto& tour : solved.tours) {
    out.tours.emplace_back();
    for (int local : tour) out.tours.back().push_back(pool[local]);
  }
  return out;
}

// The objective if the agents of `group` had the costs of `split`.
Objective objective_with_split(const TourState& s, const std::vector<int>& group,
                               const GroupSplit& split) {
  std::vector<int32_t> costs = s.cost_;
  for (size_t k = 0; k < group.size(); ++k) costs[group[k]] = split.costs[k];
  return objective_of(costs);
}

void apply_split(TourState& s, const std::vector<int>& group, GroupSplit& split) {
  for (size_t k = 0; k < group.size(); ++k) {
    s.tours_[group[k]] = std::move(split.tours[k]);
    s.cost_[group[k]] = split.costs[k];
  }
}

// Exact re-split of a longest tour with each other tour (nearest first), when the two hold at
// most group_max_goals goals. True when the objective improved.
bool improve_pairs(TourState& s, const AssignmentOptions& options) {
  const int n = s.c().n_agents;
  const Objective current = s.objective();
  for (int a = 0; a < n; ++a) {
    if (s.cost_[a] != current.makespan) continue;
    std::vector<std::pair<int32_t, int>> near;
    for (int b = 0; b < n; ++b)
      if (b != a) near.emplace_back(tour_gap(s, a, b), b);
    std::sort(near.begin(), near.end());
    for (const auto& [gap, b] : near) {
      if (s.tours_[a].size() + s.tours_[b].size() > static_cast<size_t>(options.group_max_goals))
        continue;
      const std::vector<int> group{a, b};
      GroupSplit split = split_exactly(s, group);
      if (objective_with_split(s, group, split) < current) {
        apply_split(s, group, split);
        return true;
      }
    }
  }
  return false;
}

// Local search to a local optimum of both neighbourhoods.
void descend(TourState& s, const AssignmentOptions& options) {
  for (int pass = 0; pass < options.local_search_passes; ++pass) {
    if (improve_once(s)) continue;
    if (!improve_pairs(s, options)) break;
  }
}

// Large neighbourhood search with exact recreate: grow a region from a random longest tour by
// repeatedly adding one of the two tours nearest to the region (at random) while it holds at
// most region_max_agents agents and group_max_goals goals; re-split the region exactly; descend.
// A result no worse than the current one is kept (equal moves drift along the min-max plateau).
void improve_regions(TourState& s, const AssignmentOptions& options, Rng& rng) {
  const TourCosts& c = s.c();
  const int n = c.n_agents;
  TourState best = s, current = s;
  const int32_t bound = assignment_lower_bound(c);
  for (int it = 0; it < options.lns_iterations && best.objective().makespan > bound; ++it) {
    const Objective now = current.objective();
    std::vector<int> longest;
    for (int a = 0; a < n; ++a)
      if (current.cost_[a] == now.makespan) longest.push_back(a);
    std::vector<int> group{longest[rng.below(longest.size())]};
    std::vector<uint8_t> in(static_cast<size_t>(n), 0);
    in[group[0]] = 1;
    size_t goals = current.tours_[group[0]].size();
    while (static_cast<int>(group.size()) < options.region_max_agents) {
      std::vector<std::pair<int32_t, int>> near;
      for (int b = 0; b < n; ++b) {
        if (in[b] ||
            goals + current.tours_[b].size() > static_cast<size_t>(options.group_max_goals))
          continue;
        int32_t d = kInfCost;
        for (int a : group) d = std::min(d, tour_gap(current, a, b));
        near.emplace_back(d, b);
      }
      if (near.empty()) break;
      const size_t take = std::min<size_t>(2, near.size());
      std::partial_sort(near.begin(), near.begin() + take, near.end());
      const int b = near[rng.below(take)].second;
      group.push_back(b);
      in[b] = 1;
      goals += current.tours_[b].size();
    }
    if (goals > static_cast<size_t>(options.group_max_goals)) continue;  // one tour too long
    TourState cand = current;
    GroupSplit split = split_exactly(cand, group);
    apply_split(cand, group, split);
    descend(cand, options);
    if (cand.objective() <= now) current = std::move(cand);
    if (current.objective() < best.objective()) best = current;
  }
  s = std::move(best);
}

}  // namespace

Assignment assign_heuristic(const TourCosts& c, const AssignmentOptions& options) {
  TourState s(c);
  std::vector<int> all(static_cast<size_t>(c.n_goals));
  for (int j = 0; j < c.n_goals; ++j) all[j] = j;
  insert_greedily(s, all);
  for (int a = 0; a < c.n_agents; ++a) s.reorder(a);
  descend(s, options);
  Rng rng(options.lns_seed);
  improve_regions(s, options, rng);
  Assignment out;
  out.tours = s.tours_;
  finish(c, out);
  return out;
}

int32_t assignment_lower_bound(const TourCosts& c) {
  if (c.n_goals == 0 || c.n_agents == 0) return 0;
  // (1) Some agent must reach the farthest goal from every start.
  int32_t far = 0;
  std::vector<int32_t> root(static_cast<size_t>(c.n_goals), kInfCost);
  for (int j = 0; j < c.n_goals; ++j) {
    for (int a = 0; a < c.n_agents; ++a) root[j] = std::min(root[j], c.from_start(a, j));
    far = std::max(far, root[j]);
  }
  // (2) The tours form a spanning forest of the goals rooted at the starts, so their total is at
  // least the minimum spanning tree over {starts as one root} + goals (Prim), and the longest
  // tour at least that total / n_agents.
  std::vector<int32_t> key = root;
  std::vector<uint8_t> in(static_cast<size_t>(c.n_goals), 0);
  int64_t total = 0;
  for (int step = 0; step < c.n_goals; ++step) {
    int pick = -1;
    for (int j = 0; j < c.n_goals; ++j)
      if (!in[j] && (pick < 0 || key[j] < key[pick])) pick = j;
    in[pick] = 1;
    total += key[pick];
    for (int j = 0; j < c.n_goals; ++j)
      if (!in[j]) key[j] = std::min(key[j], c.leg(pick, j));
  }
  const int64_t share = (total + c.n_agents - 1) / c.n_agents;
  return static_cast<int32_t>(std::min<int64_t>(kInfCost, std::max<int64_t>(far, share)));
}

Assignment assign_goals(const TourCosts& c, const AssignmentOptions& options) {
  int64_t work = c.n_agents;
  for (int i = 0; i < c.n_goals && work <= options.exact_max_work; ++i) work *= 3;
  if (c.n_goals <= options.exact_max_goals && work <= options.exact_max_work)
    return assign_exact(c);
  return assign_heuristic(c, options);
}

}  // namespace areq
