// The test episodes of a run, reproduced without LibTorch (DESIGN §2 "test episodes come
// from a separate seed stream"): `areq eval` and the trainer's evaluation play episode 0 of each
// env j of an EnvPool seeded with derive_seed(run_seed, "test", 0) (run/trainer.cc test_seed),
// i.e. GapEnv::reset(test_episode_seed(run_seed, j)). `areq plan` plays the very same episodes,
// so solver and learner numbers compare episode by episode.
#pragma once

#include <cstdint>

#include "env/rng.h"

namespace areq {

// The test stream id ("test" in ASCII); the trainer's test_seed() uses test_pool_seed() below.
// tests/plan/test_episodes_test.cc pins the resulting seeds to ones recorded by `areq eval`.
inline constexpr uint64_t kTestSeedStream = 0x74657374ULL;

// The EnvPool seed of a run's test episodes (run/trainer.cc test_seed(config)).
inline uint64_t test_pool_seed(uint64_t run_seed) {
  return derive_seed(run_seed, kTestSeedStream, 0);
}

// The episode seed of test episode j (env j of the test pool, its first episode).
inline uint64_t test_episode_seed(uint64_t run_seed, int j) {
  return derive_seed(test_pool_seed(run_seed), static_cast<uint64_t>(j), 0);
}

}  // namespace areq
