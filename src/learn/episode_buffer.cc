// Episode replay buffer (DESIGN §4).
#include "learn/episode_buffer.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace areq {

EpisodeBatch EpisodeBatch::to(const torch::Device& device) const {
  EpisodeBatch b;
  b.local_map = local_map.to(device);
  b.local_goals = local_goals.to(device);
  b.goal_count = goal_count.to(device);
  b.goal_dist = goal_dist.to(device);
  b.state = state.to(device);
  b.actions = actions.to(device);
  b.reward = reward.to(device);
  b.terminated = terminated.to(device);
  b.filled = filled.to(device);
  return b;
}

EpisodeBuffer::EpisodeBuffer(const EnvSpec& spec, int64_t capacity)
    : spec_(spec), capacity_(capacity), max_steps_(spec.episode_limit) {
  if (capacity < 1)
    throw std::invalid_argument("buffer_size = " + std::to_string(capacity) +
                                " is invalid: expected an integer >= 1");
  const int64_t C = capacity, T1 = max_steps_ + 1, n = spec.n_agents, F = spec.fov;
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat32);
  // Allocated lazily by the OS (torch::empty); every slot is fully written before it is read.
  data_.local_map = torch::empty({C, T1, n, 2, F, F}, f32);
  data_.local_goals = torch::empty({C, T1, n, spec.max_local_goals, 2}, f32);
  data_.goal_count = torch::empty({C, T1, n}, torch::kInt64);
  data_.goal_dist = torch::empty({C, T1, n, spec.goal_dist_size()}, f32);
  data_.state = torch::empty({C, T1, spec.state_size()}, f32);
  data_.actions = torch::empty({C, max_steps_, n}, torch::kInt64);
  data_.reward = torch::empty({C, max_steps_}, f32);
  data_.terminated = torch::empty({C, max_steps_}, f32);
  data_.filled = torch::empty({C, max_steps_}, f32);
  committed_.assign(static_cast<size_t>(C), 0);
}

int64_t EpisodeBuffer::reserve() {
  const int64_t slot = next_;
  next_ = (next_ + 1) % capacity_;
  if (committed_[slot]) {
    committed_[slot] = 0;
    --size_;
  }
  return slot;
}

namespace {
template <typename T>
void copy_row(torch::Tensor& dst, int64_t slot, int64_t t, const T* src, int64_t count) {
  T* base = dst.data_ptr<T>() + (slot * dst.size(1) + t) * count;
  std::memcpy(base, src, static_cast<size_t>(count) * sizeof(T));
}
}  // namespace

void EpisodeBuffer::write_obs(int64_t slot, int64_t t, const StepView& v) {
  TORCH_CHECK(t >= 0 && t <= max_steps_, "write_obs: t = ", t, " outside [0, ", max_steps_, "]");
  const int64_t n = spec_.n_agents;
  copy_row(data_.local_map, slot, t, v.local_map, n * spec_.local_map_size());
  copy_row(data_.local_goals, slot, t, v.local_goals, n * spec_.local_goals_size());
  copy_row(data_.goal_dist, slot, t, v.goal_dist, n * spec_.goal_dist_size());
  copy_row(data_.state, slot, t, v.state, spec_.state_size());
  int64_t* count = data_.goal_count.data_ptr<int64_t>() + (slot * (max_steps_ + 1) + t) * n;
  for (int64_t i = 0; i < n; ++i) count[i] = v.goal_count[i];
}

void EpisodeBuffer::write_step(int64_t slot, int64_t t, const int32_t* actions, float reward,
                               bool terminated) {
  TORCH_CHECK(t >= 0 && t < max_steps_, "write_step: t = ", t, " outside [0, ", max_steps_, ")");
  const int64_t n = spec_.n_agents;
  int64_t* a = data_.actions.data_ptr<int64_t>() + (slot * max_steps_ + t) * n;
  for (int64_t i = 0; i < n; ++i) a[i] = actions[i];
  data_.reward.data_ptr<float>()[slot * max_steps_ + t] = reward;
  data_.terminated.data_ptr<float>()[slot * max_steps_ + t] = terminated ? 1.0f : 0.0f;
}

void EpisodeBuffer::commit(int64_t slot, int64_t length) {
  TORCH_CHECK(length >= 1 && length <= max_steps_, "commit: length = ", length);
  const int64_t T = max_steps_;
  auto pad = [&](torch::Tensor& x, int64_t from, int64_t until) {
    if (from < until) x[slot].narrow(0, from, until - from).zero_();
  };
  // Observations exist for steps 0..length; steps are real for 0..length-1.
  pad(data_.local_map, length + 1, T + 1);
  pad(data_.local_goals, length + 1, T + 1);
  pad(data_.goal_count, length + 1, T + 1);
  pad(data_.goal_dist, length + 1, T + 1);
  pad(data_.state, length + 1, T + 1);
  pad(data_.actions, length, T);
  pad(data_.reward, length, T);
  pad(data_.terminated, length, T);
  data_.filled[slot].zero_();
  data_.filled[slot].narrow(0, 0, length).fill_(1.0f);
  if (!committed_[slot]) {
    committed_[slot] = 1;
    ++size_;
  }
}

EpisodeBatch EpisodeBuffer::gather(const std::vector<int64_t>& slots) const {
  const torch::Tensor index = torch::tensor(slots, torch::kInt64);
  EpisodeBatch b;
  b.filled = data_.filled.index_select(0, index);
  const int64_t T = std::max<int64_t>(1, b.filled.sum(1).max().item<float>());
  b.filled = b.filled.narrow(1, 0, T).contiguous();
  auto take = [&](const torch::Tensor& x, int64_t steps) {
    return x.index_select(0, index).narrow(1, 0, steps).contiguous();
  };
  b.local_map = take(data_.local_map, T + 1);
  b.local_goals = take(data_.local_goals, T + 1);
  b.goal_count = take(data_.goal_count, T + 1);
  b.goal_dist = take(data_.goal_dist, T + 1);
  b.state = take(data_.state, T + 1);
  b.actions = take(data_.actions, T);
  b.reward = take(data_.reward, T);
  b.terminated = take(data_.terminated, T);
  return b;
}

EpisodeBatch EpisodeBuffer::sample(int64_t batch_size, Rng& rng) const {
  if (batch_size > size_)
    throw std::logic_error("sample: " + std::to_string(batch_size) + " episodes asked, " +
                           std::to_string(size_) + " in the buffer");
  std::vector<int64_t> available;
  available.reserve(static_cast<size_t>(size_));
  for (int64_t s = 0; s < capacity_; ++s)
    if (committed_[s]) available.push_back(s);
  for (int64_t i = 0; i < batch_size; ++i) {  // partial Fisher-Yates
    const int64_t j = i + static_cast<int64_t>(rng.below(available.size() - i));
    std::swap(available[i], available[j]);
  }
  available.resize(static_cast<size_t>(batch_size));
  return gather(available);
}

void EpisodeBuffer::save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  archive.write("local_map", data_.local_map);
  archive.write("local_goals", data_.local_goals);
  archive.write("goal_count", data_.goal_count);
  archive.write("goal_dist", data_.goal_dist);
  archive.write("state", data_.state);
  archive.write("actions", data_.actions);
  archive.write("reward", data_.reward);
  archive.write("terminated", data_.terminated);
  archive.write("filled", data_.filled);
  std::vector<int64_t> counters = {next_, size_};
  archive.write("counters", torch::tensor(counters, torch::kInt64));
  std::vector<int64_t> committed(committed_.begin(), committed_.end());
  archive.write("committed", torch::tensor(committed, torch::kInt64));
  archive.save_to(path);
}

void EpisodeBuffer::load(const std::string& path) {
  torch::serialize::InputArchive archive;
  archive.load_from(path);
  auto read = [&](const char* key, torch::Tensor& dst) {
    torch::Tensor x;
    archive.read(key, x);
    TORCH_CHECK(x.sizes() == dst.sizes(), "buffer checkpoint ", path, ": ", key, " has shape ",
                x.sizes(), ", expected ", dst.sizes());
    dst.copy_(x);
  };
  read("local_map", data_.local_map);
  read("local_goals", data_.local_goals);
  read("goal_count", data_.goal_count);
  read("goal_dist", data_.goal_dist);
  read("state", data_.state);
  read("actions", data_.actions);
  read("reward", data_.reward);
  read("terminated", data_.terminated);
  read("filled", data_.filled);
  torch::Tensor counters, committed;
  archive.read("counters", counters);
  archive.read("committed", committed);
  next_ = counters[0].item<int64_t>();
  size_ = counters[1].item<int64_t>();
  for (int64_t s = 0; s < capacity_; ++s) committed_[s] = committed[s].item<int64_t>() != 0;
}

}  // namespace areq
