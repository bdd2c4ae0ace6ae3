// The episode replay buffer (learn/episode_buffer.h; DESIGN §4): ring wrap-around, uniform
// sampling of distinct episodes, batches cut to the longest filled episode, the filled mask,
// zeroed padding on reused slots, and the save/load round trip.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include "common/files.h"
#include "env/scenario.h"
#include "learn/episode_buffer.h"
#include "learn/tiny_buffer_spec.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

// Writes episode `id` of `length` steps into a freshly reserved slot: every observation value
// of step t is 100 id + t (+ .5 for the state), goal counts id % 3, actions (id + t) % 5,
// reward id + t / 10, terminated at the last step when id is even. Returns the slot.
int64_t write_episode(EpisodeBuffer& buffer, const EnvSpec& s, int id, int length) {
  const int64_t slot = buffer.reserve();
  for (int t = 0; t <= length; ++t) {
    const float v = 100.0f * id + t;
    std::vector<float> local_map(s.n_agents * s.local_map_size(), v);
    std::vector<float> local_goals(s.n_agents * s.local_goals_size(), v);
    std::vector<int32_t> count(s.n_agents, id % 3);
    std::vector<float> goal_dist(s.n_agents * s.goal_dist_size(), v);
    std::vector<float> state(s.state_size(), v + 0.5f);
    buffer.write_obs(slot, t,
                     StepView{local_map.data(), local_goals.data(), count.data(), goal_dist.data(),
                              state.data()});
  }
  for (int t = 0; t < length; ++t) {
    std::vector<int32_t> actions(s.n_agents, (id + t) % 5);
    buffer.write_step(slot, t, actions.data(), id + t / 10.0f, id % 2 == 0 && t == length - 1);
  }
  buffer.commit(slot, length);
  return slot;
}

// The episode id a batch row holds (its reward at t = 0 is the id).
int id_of(const EpisodeBatch& b, int64_t row) {
  return static_cast<int>(std::lround(b.reward[row][0].item<float>()));
}

TEST(EpisodeBuffer, RejectsCapacityBelowOne) {
  EXPECT_THROW(EpisodeBuffer(test::tiny_buffer_spec(), 0), std::invalid_argument);
}

TEST(EpisodeBuffer, RingWrapsAroundOverwritingTheOldest) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer buffer(s, 3);
  std::vector<int64_t> slots;
  for (int id = 0; id < 5; ++id) {
    slots.push_back(write_episode(buffer, s, id, 2));
    EXPECT_EQ(buffer.size(), std::min(id + 1, 3));
  }
  EXPECT_EQ(slots, (std::vector<int64_t>{0, 1, 2, 0, 1}));
  const EpisodeBatch b = buffer.gather({0, 1, 2});
  EXPECT_EQ(id_of(b, 0), 3);
  EXPECT_EQ(id_of(b, 1), 4);
  EXPECT_EQ(id_of(b, 2), 2);
  // Sampling all three gives exactly the three newest episodes.
  Rng rng(1);
  const EpisodeBatch all = buffer.sample(3, rng);
  std::set<int> ids;
  for (int64_t r = 0; r < 3; ++r) ids.insert(id_of(all, r));
  EXPECT_EQ(ids, (std::set<int>{2, 3, 4}));
  EXPECT_THROW(buffer.sample(4, rng), std::logic_error);
}

TEST(EpisodeBuffer, ReservedSlotLeavesTheSampleableSetUntilCommitted) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer buffer(s, 2);
  write_episode(buffer, s, 0, 1);
  write_episode(buffer, s, 1, 1);
  ASSERT_EQ(buffer.size(), 2);
  const int64_t slot = buffer.reserve();  // slot 0: episode 0 is being overwritten
  EXPECT_EQ(slot, 0);
  EXPECT_EQ(buffer.size(), 1);
  Rng rng(2);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(id_of(buffer.sample(1, rng), 0), 1);
}

TEST(EpisodeBuffer, SampleDrawsDistinctEpisodesUniformly) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer buffer(s, 10);
  for (int id = 0; id < 10; ++id) write_episode(buffer, s, id, 1 + id % 4);
  Rng rng(3);
  std::vector<int> count(10, 0);
  const int draws = 2000;
  for (int d = 0; d < draws; ++d) {
    const EpisodeBatch b = buffer.sample(4, rng);
    ASSERT_EQ(b.batch_size(), 4);
    std::set<int> ids;
    for (int64_t r = 0; r < 4; ++r) ids.insert(id_of(b, r));
    ASSERT_EQ(ids.size(), 4u) << "an episode was drawn twice";
    for (int id : ids) ++count[id];
  }
  // Each episode is in a batch with probability 4/10 (sd of the frequency 0.011).
  for (int id = 0; id < 10; ++id) EXPECT_NEAR(count[id] / double(draws), 0.4, 0.05) << id;
}

TEST(EpisodeBuffer, BatchIsCutToTheLongestEpisodeWithTheFilledMask) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer buffer(s, 4);
  write_episode(buffer, s, 0, 2);
  write_episode(buffer, s, 1, 3);
  write_episode(buffer, s, 2, 1);
  write_episode(buffer, s, 3, 4);
  const EpisodeBatch b = buffer.gather({0, 1, 2});
  EXPECT_EQ(b.steps(), 3);
  EXPECT_EQ(b.local_map.sizes(), (std::vector<int64_t>{3, 4, 2, 2, 3, 3}));
  EXPECT_EQ(b.local_goals.sizes(), (std::vector<int64_t>{3, 4, 2, 2, 2}));
  EXPECT_EQ(b.goal_count.sizes(), (std::vector<int64_t>{3, 4, 2}));
  EXPECT_EQ(b.goal_dist.sizes(), (std::vector<int64_t>{3, 4, 2, 8}));
  EXPECT_EQ(b.state.sizes(), (std::vector<int64_t>{3, 4, s.state_size()}));
  EXPECT_EQ(b.actions.sizes(), (std::vector<int64_t>{3, 3, 2}));
  const torch::Tensor want =
      torch::tensor({1.0f, 1.0f, 0.0f, 1.0f, 1.0f, 1.0f, 1.0f, 0.0f, 0.0f}).view({3, 3});
  EXPECT_TRUE(torch::equal(b.filled, want)) << b.filled;
  // Values as written: episode 1, step 2.
  EXPECT_EQ(b.local_map[1][2].max().item<float>(), 102.0f);
  EXPECT_EQ(b.local_map[1][2].min().item<float>(), 102.0f);
  EXPECT_EQ(b.state[1][3][0].item<float>(), 103.5f);
  EXPECT_EQ(b.actions[1][2][1].item<int64_t>(), 3);
  EXPECT_FLOAT_EQ(b.reward[1][2].item<float>(), 1.2f);
  EXPECT_EQ(b.goal_count[1][0][0].item<int64_t>(), 1);
  // Episode 0 (even id) terminated at its last step; episode 1 (odd) did not.
  EXPECT_EQ(b.terminated[0][1].item<float>(), 1.0f);
  EXPECT_EQ(b.terminated[1].sum().item<float>(), 0.0f);
  EXPECT_EQ(buffer.gather({3}).steps(), 4);
}

// A slot first holding a full-length episode, then reused for a shorter one, holds zeros (not
// the old values) in its padding.
TEST(EpisodeBuffer, PaddingOfReusedSlotsIsZeroed) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer two(s, 2);
  write_episode(two, s, 5, 4);
  write_episode(two, s, 1, 4);
  write_episode(two, s, 4, 2);  // slot 0, over the length-4 episode 5
  const EpisodeBatch p = two.gather({0, 1});
  ASSERT_EQ(p.steps(), 4);
  EXPECT_EQ(id_of(p, 0), 4);
  for (int64_t t = 3; t <= 4; ++t) {  // observations after the last one (t = 2)
    EXPECT_EQ(p.local_map[0][t].abs().sum().item<float>(), 0.0f) << t;
    EXPECT_EQ(p.local_goals[0][t].abs().sum().item<float>(), 0.0f) << t;
    EXPECT_EQ(p.goal_count[0][t].abs().sum().item<int64_t>(), 0) << t;
    EXPECT_EQ(p.goal_dist[0][t].abs().sum().item<float>(), 0.0f) << t;
    EXPECT_EQ(p.state[0][t].abs().sum().item<float>(), 0.0f) << t;
  }
  EXPECT_EQ(p.local_map[0][2].min().item<float>(), 402.0f);  // the final observation is kept
  for (int64_t t = 2; t < 4; ++t) {
    EXPECT_EQ(p.actions[0][t].abs().sum().item<int64_t>(), 0) << t;
    EXPECT_EQ(p.reward[0][t].item<float>(), 0.0f) << t;
    EXPECT_EQ(p.terminated[0][t].item<float>(), 0.0f) << t;
    EXPECT_EQ(p.filled[0][t].item<float>(), 0.0f) << t;
  }
  EXPECT_EQ(p.terminated[0][1].item<float>(), 1.0f);  // episode 4 (even) ended at t = 1
}

TEST(EpisodeBuffer, SaveLoadRoundTrip) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer a(s, 4);
  for (int id = 0; id < 6; ++id) write_episode(a, s, id, 1 + id % 4);
  a.reserve();  // slot 2 reserved, not committed: size 3, next slot 3
  ASSERT_EQ(a.size(), 3);
  const fs::path path = fs::path(::testing::TempDir()) / "areq_buffer_roundtrip.bin";
  a.save(path.string());

  EpisodeBuffer b(s, 4);
  for (int id = 0; id < 4; ++id) write_episode(b, s, 10 + id, 4);  // every slot, other values
  b.load(path.string());
  EXPECT_EQ(b.size(), 3);
  // Every tensor of the committed slots, padding included, bit for bit (slot 2 is reserved: its
  // contents are never read, so the file does not hold them).
  const EpisodeBatch ga = a.gather({0, 1, 3}), gb = b.gather({0, 1, 3});
  for (const auto& f : EpisodeBatch::fields())
    EXPECT_TRUE(torch::equal(ga.*f.member, gb.*f.member)) << f.name;
  // The ring counters and the committed set: same samples, same next slot.
  Rng ra(4), rb(4);
  for (int k = 0; k < 5; ++k) {
    const EpisodeBatch sa = a.sample(3, ra), sb = b.sample(3, rb);
    EXPECT_TRUE(torch::equal(sa.reward, sb.reward));
    std::set<int> ids;
    for (int64_t r = 0; r < 3; ++r) ids.insert(id_of(sb, r));
    EXPECT_EQ(ids, (std::set<int>{3, 4, 5}));  // slot 2 is reserved
  }
  EXPECT_EQ(a.reserve(), 3);
  EXPECT_EQ(b.reserve(), 3);
  fs::remove(path);
}

// Columns of 0/1 (stored as bits), of small integers (bytes) and of anything else (raw words,
// -0.0 and NaN-free fractions included) come back bit for bit.
TEST(EpisodeBuffer, EveryColumnClassRoundTrips) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer a(s, 3);
  Rng rng(11);
  for (int e = 0; e < 3; ++e) {
    const int64_t slot = a.reserve();
    const int length = 2 + e;
    for (int t = 0; t <= length; ++t) {
      std::vector<float> local_map(s.n_agents * s.local_map_size());
      for (float& v : local_map) v = static_cast<float>(rng.below(2));  // bits
      std::vector<float> local_goals(s.n_agents * s.local_goals_size());
      for (float& v : local_goals) v = static_cast<float>(rng.below(200));  // bytes
      std::vector<int32_t> count(s.n_agents, static_cast<int32_t>(rng.below(3)));
      std::vector<float> goal_dist(s.n_agents * s.goal_dist_size());
      for (float& v : goal_dist) v = static_cast<float>(rng.uniform01()) - 0.5f;  // words
      goal_dist[0] = -0.0f;
      std::vector<float> state(s.state_size());
      for (size_t i = 0; i < state.size(); ++i)
        state[i] = i % 2 ? static_cast<float>(rng.below(2)) : static_cast<float>(rng.below(300));
      a.write_obs(slot, t,
                  StepView{local_map.data(), local_goals.data(), count.data(), goal_dist.data(),
                           state.data()});
    }
    for (int t = 0; t < length; ++t) {
      std::vector<int32_t> actions(s.n_agents, static_cast<int32_t>(rng.below(5)));
      a.write_step(slot, t, actions.data(), -1.0f + 5.0f * (t == 1), t == length - 1);
    }
    a.commit(slot, length);
  }
  const fs::path path = fs::path(::testing::TempDir()) / "areq_buffer_classes.bin";
  a.save(path.string());
  EpisodeBuffer b(s, 3);
  b.load(path.string());
  const EpisodeBatch ga = a.gather({0, 1, 2}), gb = b.gather({0, 1, 2});
  for (const auto& f : EpisodeBatch::fields()) {
    const torch::Tensor x = ga.*f.member, y = gb.*f.member;
    ASSERT_EQ(x.sizes(), y.sizes()) << f.name;
    EXPECT_EQ(std::memcmp(x.data_ptr(), y.data_ptr(), x.numel() * x.element_size()), 0)
        << f.name;  // bitwise: -0.0 stays -0.0
  }
  fs::remove(path);
}

// buffer.bin holds the committed episodes only: an empty buffer's file is a few hundred bytes and
// one episode more adds about what that episode's real steps take, not the ring's capacity.
TEST(EpisodeBuffer, CheckpointScalesWithTheEpisodesItHolds) {
  const EnvSpec s = test::tiny_buffer_spec();
  const fs::path dir = fs::path(::testing::TempDir()) / "areq_buffer_sizes";
  fs::create_directories(dir);
  auto size_with = [&](int episodes, int capacity) {
    EpisodeBuffer b(s, capacity);
    for (int id = 0; id < episodes; ++id) write_episode(b, s, id, 3);
    const fs::path path = dir / ("b" + std::to_string(episodes) + "_" + std::to_string(capacity));
    b.save(path.string());
    return static_cast<double>(fs::file_size(path));
  };
  const double empty_small = size_with(0, 4), empty_big = size_with(0, 4000);
  const double one = size_with(1, 4000), ten = size_with(10, 4000);
  EXPECT_LT(empty_big, 2000.0);
  EXPECT_LT(std::abs(empty_big - empty_small), 50.0);  // the capacity costs nothing
  EXPECT_GT(ten, one);
  // One 3-step episode's raw tensors take 4 * (T+1 rows of observations and state) bytes and
  // more; its file share stays below that raw size.
  const double raw_episode =
      4.0 * 4 *
      (s.n_agents * (s.local_map_size() + s.local_goals_size() + s.goal_dist_size()) +
       s.state_size());
  EXPECT_LT((ten - one) / 9.0, raw_episode);
  fs::remove_all(dir);
}

// A truncated, corrupted or foreign buffer file is a ConfigError naming the file; a buffer of
// another capacity is refused with both shapes.
TEST(EpisodeBuffer, ADamagedCheckpointIsNamed) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer a(s, 4);
  for (int id = 0; id < 4; ++id) write_episode(a, s, id, 2 + id % 3);
  const fs::path path = fs::path(::testing::TempDir()) / "areq_buffer_damaged.bin";
  a.save(path.string());
  const std::string good = test::read_text(path);
  auto expect_error = [&](const std::string& bytes, const std::string& part, int capacity = 4) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    EpisodeBuffer b(s, capacity);
    try {
      b.load(path.string());
      FAIL() << "loaded: " << part;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
    }
  };
  expect_error(good.substr(0, good.size() - 20), "damaged");
  std::string flipped = good;
  flipped[flipped.size() - 30] ^= 0x5a;
  expect_error(flipped, "damaged");
  expect_error("not a buffer at all", "not a buffer checkpoint");
  expect_error(good.substr(0, 12), "truncated");
  expect_error(good, "another scenario or buffer_size", 8);
  // A body size beyond what the episodes can hold is refused before anything is allocated (the
  // CRC covers the body, not the header).
  const size_t at = good.find("\"body_bytes\":");
  ASSERT_NE(at, std::string::npos);
  const size_t end = good.find_first_not_of("0123456789", at + 13);
  expect_error(good.substr(0, at + 13) + "1000000000000" + good.substr(end),
               "'body_bytes' is 1000000000000, expected at most ");
  // Contents a valid CRC can still carry: an action outside the five.
  EpisodeBuffer c(s, 4);
  const int64_t slot = write_episode(c, s, 0, 2);
  const std::vector<int32_t> bad_actions(s.n_agents, 9);
  c.write_step(slot, 1, bad_actions.data(), 0.0f, false);
  c.save(path.string());
  expect_error(test::read_text(path), "the episode in slot 0: an action is outside [0, 5)");
  fs::remove(path);
}

// The format before buffer.bin (buffer.pt: every field as a tensor, the ring's counters
// [next, size] and the committed flags) still loads, and its counters are checked against the
// ring before they are used: a next slot outside it, or a size that is not the number of
// committed slots, would index out of bounds in the next round.
TEST(EpisodeBuffer, TheOlderTorchArchiveLoadsAndItsCountersAreChecked) {
  const EnvSpec s = test::tiny_buffer_spec();
  EpisodeBuffer a(s, 4);
  for (int id = 0; id < 4; ++id) write_episode(a, s, id, s.episode_limit);  // full length
  const EpisodeBatch all = a.gather({0, 1, 2, 3});
  const fs::path path = fs::path(::testing::TempDir()) / "areq_buffer_archive.pt";
  auto write_archive = [&](const torch::Tensor& counters, const torch::Tensor& committed) {
    torch::serialize::OutputArchive archive;
    for (const auto& f : EpisodeBatch::fields()) archive.write(f.name, all.*f.member);
    archive.write("counters", counters);
    archive.write("committed", committed);
    archive.save_to(path.string());
  };
  write_archive(torch::tensor({0, 4}, torch::kLong), torch::ones({4}, torch::kLong));
  EpisodeBuffer b(s, 4);
  b.load_torch_archive(path.string());
  EXPECT_EQ(b.size(), 4);
  const EpisodeBatch back = b.gather({0, 1, 2, 3});
  for (const auto& f : EpisodeBatch::fields())
    EXPECT_TRUE(torch::equal(all.*f.member, back.*f.member)) << f.name;
  EXPECT_EQ(b.reserve(), 0);

  auto expect_error = [&](const torch::Tensor& counters, const torch::Tensor& committed,
                          const std::string& part) {
    write_archive(counters, committed);
    EpisodeBuffer c(s, 4);
    try {
      c.load_torch_archive(path.string());
      FAIL() << "loaded: " << part;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path.string() + ": buffer checkpoint is damaged"), std::string::npos)
          << msg;
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
    }
  };
  const torch::Tensor ones = torch::ones({4}, torch::kLong);
  expect_error(torch::tensor({1000000, 4}, torch::kLong), ones, "next slot 1000000 and size 4");
  expect_error(torch::tensor({-5, 4}, torch::kLong), ones, "next slot -5");
  expect_error(torch::tensor({0, 7}, torch::kLong), ones, "size 7, expected a slot in [0, 4)");
  expect_error(torch::tensor({0, 3}, torch::kLong), torch::ones({3}, torch::kLong),
               "committed 3; expected 2 and 4");
  expect_error(torch::tensor({0}, torch::kLong), ones, "counters has 1 values");
  fs::remove(path);
}

}  // namespace
}  // namespace areq
