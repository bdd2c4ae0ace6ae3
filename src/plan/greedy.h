// The greedy decentralized heuristic (`areq plan --solver greedy`): every agent walks
// its BFS-shortest path to the nearest uncollected goal, ignoring the other agents; the env's
// collision rules then decide what happens. It is the floor a learned policy must clearly beat.
//
// Exactly, for each agent every step: the target is the uncollected goal with the smallest BFS
// distance from the agent's cell (ties: the lowest goal id); the action is the first of up, down,
// left, right whose cell is one step closer to the target; stay when no goal is reachable.
#pragma once

#include <cstdint>

#include "env/gap_env.h"

namespace areq {

// Writes env.spec().n_agents actions for the env's current state (its distance fields must be on).
void greedy_actions(const GapEnv& env, int32_t* actions);

}  // namespace areq
