// Episode replay buffer (pymarl style; DESIGN §4): a ring of `capacity` padded episodes of at
// most `episode_limit` steps, stored as CPU tensors [capacity, T+1, ...] (observations and
// state) and [capacity, T, ...] (actions, reward, terminated, filled). Episodes are written in
// place, step by step, into slots reserved for them; sampling draws episodes uniformly without
// replacement and cuts the batch to its longest filled episode.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "env/rng.h"
#include "env/scenario.h"

namespace areq {

struct EpisodeBatch {
  torch::Tensor local_map;    // [B, T+1, n, 2, F, F]
  torch::Tensor local_goals;  // [B, T+1, n, K, 2]
  torch::Tensor goal_count;   // [B, T+1, n] int64
  torch::Tensor goal_dist;    // [B, T+1, n, 8]
  torch::Tensor state;        // [B, T+1, state_dim]
  torch::Tensor actions;      // [B, T, n] int64
  torch::Tensor reward;       // [B, T]
  torch::Tensor terminated;   // [B, T]: 1 where the step ended the episode by collecting all goals
  torch::Tensor filled;       // [B, T]: 1 for real steps, 0 for padding

  int64_t batch_size() const { return actions.size(0); }
  int64_t steps() const { return actions.size(1); }
  EpisodeBatch to(const torch::Device& device) const;

  // Every tensor with its name: the one list that moving, padding, gathering and saving use.
  // `per_observation` fields have T+1 steps (observations and state), the others T.
  struct Field {
    const char* name;
    torch::Tensor EpisodeBatch::*member;
    bool per_observation;
  };
  static const std::vector<Field>& fields();
};

// Pointers to one env's step outputs (an EnvPool row); see PoolBuffers.
struct StepView {
  const float* local_map;
  const float* local_goals;
  const int32_t* goal_count;
  const float* goal_dist;
  const float* state;
};

class EpisodeBuffer {
 public:
  EpisodeBuffer(const EnvSpec& spec, int64_t capacity);

  int64_t capacity() const { return capacity_; }
  int64_t size() const { return size_; }  // episodes available for sampling
  int64_t max_steps() const { return max_steps_; }

  // Reserves the next slot of the ring for an episode being collected. The slot leaves the
  // sampleable set until commit().
  int64_t reserve();
  // Writes the observation/state at step t (0..T) of the episode in `slot`.
  void write_obs(int64_t slot, int64_t t, const StepView& view);
  // Writes the transition taken at step t.
  void write_step(int64_t slot, int64_t t, const int32_t* actions, float reward, bool terminated);
  // Marks the first `length` steps filled, zeroes the padding, and makes the slot sampleable.
  void commit(int64_t slot, int64_t length);

  EpisodeBatch sample(int64_t batch_size, Rng& rng) const;
  // The episodes in `slots`, cut to their longest (tests, the naive benchmark).
  EpisodeBatch gather(const std::vector<int64_t>& slots) const;

  // Checkpointing (learn/buffer_checkpoint.h): the committed episodes and the ring counters,
  // compactly and losslessly, fsynced; IoError when the file cannot be written, ConfigError
  // naming the file when it is damaged or of another buffer shape.
  void save(const std::string& path) const;
  void load(const std::string& path);
  // Reads the torch-archive buffer.pt of checkpoints written before buffer.bin (every tensor
  // whole), for resuming such runs.
  void load_torch_archive(const std::string& path);

 private:
  EnvSpec spec_;
  int64_t capacity_, max_steps_;
  int64_t next_ = 0, size_ = 0;
  std::vector<uint8_t> committed_;
  EpisodeBatch data_;
};

}  // namespace areq
