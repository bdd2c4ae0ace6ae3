// Smoke test: a generated episode runs to its end (replaced by the full suites).
#include <gtest/gtest.h>

#include "env/gap_env.h"

namespace areq {
TEST(GapEnvSmoke, RandomEpisodeEnds) {
  ScenarioConfig c;
  GapEnv env(c);
  env.reset(1);
  ObsBuffers buf(env.spec());
  std::vector<int32_t> a(c.n_agents, 1);
  int steps = 0;
  while (!env.done()) {
    env.step(a.data());
    env.write_observations(buf.view());
    ++steps;
  }
  EXPECT_LE(steps, c.episode_limit);
}
}  // namespace areq
