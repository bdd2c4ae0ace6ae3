// Episode replay buffer (DESIGN §4).
#include "learn/episode_buffer.h"

#include "common/file_io.h"
#include "env/scenario.h"  // ConfigError
#include "learn/buffer_checkpoint.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace areq {

const std::vector<EpisodeBatch::Field>& EpisodeBatch::fields() {
  static const std::vector<Field> all = {
      {"local_map", &EpisodeBatch::local_map, true},
      {"local_goals", &EpisodeBatch::local_goals, true},
      {"goal_count", &EpisodeBatch::goal_count, true},
      {"goal_dist", &EpisodeBatch::goal_dist, true},
      {"state", &EpisodeBatch::state, true},
      {"actions", &EpisodeBatch::actions, false},
      {"reward", &EpisodeBatch::reward, false},
      {"terminated", &EpisodeBatch::terminated, false},
      {"filled", &EpisodeBatch::filled, false},
  };
  return all;
}

EpisodeBatch EpisodeBatch::to(const torch::Device& device) const {
  EpisodeBatch b;
  for (const Field& f : fields()) b.*f.member = (this->*f.member).to(device);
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
  for (const auto& f : EpisodeBatch::fields()) {
    if (f.per_observation)
      pad(data_.*f.member, length + 1, T + 1);
    else
      pad(data_.*f.member, length, T);
  }
  data_.filled[slot].narrow(0, 0, length).fill_(1.0f);
  if (!committed_[slot]) {
    committed_[slot] = 1;
    ++size_;
  }
}

EpisodeBatch EpisodeBuffer::gather(const std::vector<int64_t>& slots) const {
  const torch::Tensor index = torch::tensor(slots, torch::kInt64);
  const int64_t T =
      std::max<int64_t>(1, data_.filled.index_select(0, index).sum(1).max().item<float>());
  EpisodeBatch b;
  for (const auto& f : EpisodeBatch::fields())
    b.*f.member = (data_.*f.member)
                      .index_select(0, index)
                      .narrow(1, 0, f.per_observation ? T + 1 : T)
                      .contiguous();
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
  BufferRing ring;
  ring.next = next_;
  ring.size = size_;
  const torch::Tensor lengths = data_.filled.sum(1).to(torch::kInt64);
  const auto length = lengths.accessor<int64_t, 1>();
  for (int64_t s = 0; s < capacity_; ++s) {
    if (!committed_[s]) continue;
    ring.slots.push_back(s);
    ring.lengths.push_back(length[s]);
  }
  write_file_synced(path, encode_buffer(data_, ring));
}

void EpisodeBuffer::load(const std::string& path) {
  const BufferRing ring = decode_buffer(read_file(path), data_, path);
  next_ = ring.next;
  size_ = ring.size;
  std::fill(committed_.begin(), committed_.end(), 0);
  for (int64_t s : ring.slots) committed_[s] = 1;
}

void EpisodeBuffer::load_torch_archive(const std::string& path) {
  const auto damaged = [&](const std::string& what) {
    return ConfigError(path + ": buffer checkpoint is damaged (" + what + ")");
  };
  torch::serialize::InputArchive archive;
  torch::Tensor counters, committed;
  try {
    archive.load_from(path);
    auto read = [&](const char* key, torch::Tensor& dst) {
      torch::Tensor x;
      archive.read(key, x);
      TORCH_CHECK(x.sizes() == dst.sizes(), key, " has shape ", x.sizes(), ", expected ",
                  dst.sizes());
      dst.copy_(x);
    };
    for (const auto& f : EpisodeBatch::fields()) read(f.name, data_.*f.member);
    archive.read("counters", counters);
    archive.read("committed", committed);
    counters = counters.to(torch::kCPU, torch::kLong).flatten();
    committed = committed.to(torch::kCPU, torch::kLong).flatten();
  } catch (const c10::Error& e) {
    throw damaged(e.what_without_backtrace());
  }
  // The counters index the ring: check them against it before they are used.
  if (counters.numel() != 2 || committed.numel() != capacity_)
    throw damaged("counters has " + std::to_string(counters.numel()) + " values, committed " +
                  std::to_string(committed.numel()) + "; expected 2 and " +
                  std::to_string(capacity_));
  const int64_t next = counters[0].item<int64_t>(), size = counters[1].item<int64_t>();
  int64_t filled = 0;
  for (int64_t s = 0; s < capacity_; ++s) filled += committed[s].item<int64_t>() != 0;
  if (next < 0 || next >= capacity_ || size != filled)
    throw damaged("next slot " + std::to_string(next) + " and size " + std::to_string(size) +
                  ", expected a slot in [0, " + std::to_string(capacity_) + ") and the " +
                  std::to_string(filled) + " committed slots");
  next_ = next;
  size_ = size;
  for (int64_t s = 0; s < capacity_; ++s) committed_[s] = committed[s].item<int64_t>() != 0;
}

}  // namespace areq
