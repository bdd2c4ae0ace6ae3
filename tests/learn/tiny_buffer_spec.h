// The small scenario shape the replay-buffer tests share (episode_buffer_test.cc,
// buffer_damage_test.cc): 2 agents, 2 goals, a 3x3 view, episodes of at most 4 steps.
#pragma once

#include "env/scenario.h"

namespace areq::test {

inline EnvSpec tiny_buffer_spec() {
  EnvSpec s;
  s.n_agents = 2;
  s.n_goals = 2;
  s.fov = 3;
  s.view_radius = 1;
  s.max_local_goals = 2;
  s.episode_limit = 4;
  return s;
}

}  // namespace areq::test
