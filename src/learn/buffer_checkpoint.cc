// buffer.bin: compact, lossless replay-buffer checkpoints (DESIGN §5, §8).
#include "learn/buffer_checkpoint.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "common/json_integer.h"
#include "env/scenario.h"  // ConfigError

namespace areq {

namespace {

constexpr char kMagic[] = "AREQBUF2\n";

// A field viewed as rows of `cols` values: row (slot, t) starts at base + (slot * steps + t) *
// cols.
template <typename T>
struct Rows {
  T* base;
  int64_t steps, cols;
  T* row(int64_t slot, int64_t t) const { return base + (slot * steps + t) * cols; }
};

template <typename T>
Rows<T> rows_of(const torch::Tensor& x) {
  return {static_cast<T*>(x.data_ptr()), x.size(1), x.numel() / (x.size(0) * x.size(1))};
}

// The real steps of the committed episode i: 0..length for observations, 0..length-1 else.
int64_t real_steps(const BufferRing& ring, size_t i, bool per_observation) {
  return ring.lengths[i] + (per_observation ? 1 : 0);
}

// Column classes: every value 0 or 1 (a bit), an integer in [0, 255] (a byte), else a word.
enum ColumnClass : uint8_t { kWord = 0, kByte = 1, kBit = 2 };

template <typename T>
ColumnClass class_of(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!(v >= 0 && v <= 255) || v != static_cast<T>(static_cast<uint8_t>(v)) || std::signbit(v))
      return kWord;
  } else if (v < 0 || v > 255) {
    return kWord;
  }
  return v == 0 || v == 1 ? kBit : kByte;
}

// Appends one field: a class byte per column, then per real row its bit columns packed eight to
// a byte, its byte columns, and its other columns as raw words. Two passes over the real rows.
template <typename T>
void encode_field(const torch::Tensor& x, const BufferRing& ring, bool per_observation,
                  std::string& body, int64_t& byte_count) {
  const Rows<const T> r = rows_of<const T>(x);
  std::vector<uint8_t> cls(static_cast<size_t>(r.cols), kBit);
  for (size_t i = 0; i < ring.slots.size(); ++i)
    for (int64_t t = 0; t < real_steps(ring, i, per_observation); ++t) {
      const T* row = r.row(ring.slots[i], t);
      for (int64_t c = 0; c < r.cols; ++c) cls[c] = std::min<uint8_t>(cls[c], class_of(row[c]));
    }
  std::vector<int64_t> bits, bytes, words;
  for (int64_t c = 0; c < r.cols; ++c)
    (cls[c] == kBit ? bits : cls[c] == kByte ? bytes : words).push_back(c);
  byte_count = static_cast<int64_t>(bits.size() + bytes.size());
  body.append(reinterpret_cast<const char*>(cls.data()), cls.size());
  std::vector<char> line((bits.size() + 7) / 8 + bytes.size() + words.size() * sizeof(T));
  for (size_t i = 0; i < ring.slots.size(); ++i)
    for (int64_t t = 0; t < real_steps(ring, i, per_observation); ++t) {
      const T* row = r.row(ring.slots[i], t);
      char* out = line.data();
      std::fill(out, out + (bits.size() + 7) / 8, 0);
      for (size_t b = 0; b < bits.size(); ++b)
        if (row[bits[b]] != 0) out[b / 8] = static_cast<char>(out[b / 8] | (1 << (b % 8)));
      out += (bits.size() + 7) / 8;
      for (int64_t c : bytes) *out++ = static_cast<char>(static_cast<uint8_t>(row[c]));
      for (int64_t c : words) {
        std::memcpy(out, &row[c], sizeof(T));
        out += sizeof(T);
      }
      body.append(line.data(), line.size());
    }
}

// Reads one field back into x: zeroes each committed slot's padding rows and fills its real
// rows. `at` advances through the body.
template <typename T>
void decode_field(torch::Tensor& x, const BufferRing& ring, bool per_observation,
                  const std::string& body, size_t& at, const std::string& path) {
  const Rows<T> r = rows_of<T>(x);
  auto take = [&](size_t n) {
    if (at + n > body.size()) throw ConfigError(path + ": buffer checkpoint is truncated");
    const char* p = body.data() + at;
    at += n;
    return p;
  };
  const char* cls = take(static_cast<size_t>(r.cols));
  std::vector<int64_t> bits, bytes, words;
  for (int64_t c = 0; c < r.cols; ++c) {
    if (cls[c] != kBit && cls[c] != kByte && cls[c] != kWord)
      throw ConfigError(path + ": buffer checkpoint is damaged (column classes)");
    (cls[c] == kBit ? bits : cls[c] == kByte ? bytes : words).push_back(c);
  }
  const size_t bit_bytes = (bits.size() + 7) / 8;
  const size_t line = bit_bytes + bytes.size() + words.size() * sizeof(T);
  for (size_t i = 0; i < ring.slots.size(); ++i) {
    const int64_t n = real_steps(ring, i, per_observation);
    for (int64_t t = 0; t < n; ++t) {
      T* row = r.row(ring.slots[i], t);
      const char* in = take(line);
      for (size_t b = 0; b < bits.size(); ++b)
        row[bits[b]] = static_cast<T>((static_cast<uint8_t>(in[b / 8]) >> (b % 8)) & 1);
      in += bit_bytes;
      for (int64_t c : bytes) row[c] = static_cast<T>(static_cast<uint8_t>(*in++));
      for (int64_t c : words) {
        std::memcpy(&row[c], in, sizeof(T));
        in += sizeof(T);
      }
    }
    for (int64_t t = n; t < r.steps; ++t)  // the padding, as commit() left it
      std::fill(r.row(ring.slots[i], t), r.row(ring.slots[i], t) + r.cols, T(0));
  }
}

std::string deflate_bytes(const std::string& in) {
  uLongf size = compressBound(in.size());
  std::string out(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(out.data()), &size,
                reinterpret_cast<const Bytef*>(in.data()), in.size(), 1) != Z_OK)
    throw std::runtime_error("buffer checkpoint: zlib compression failed");
  out.resize(size);
  return out;
}

std::string inflate_bytes(const std::string& in, size_t size, const std::string& path) {
  std::string out(size, '\0');
  uLongf got = size;
  const int rc = uncompress(reinterpret_cast<Bytef*>(out.data()), &got,
                            reinterpret_cast<const Bytef*>(in.data()), in.size());
  if (rc != Z_OK || got != size)
    throw ConfigError(path +
                      ": buffer checkpoint is damaged (its compressed body does not "
                      "decompress to the size its header gives)");
  return out;
}

// A field's element type as the header names it.
const char* dtype_name(const torch::Tensor& x) {
  return x.scalar_type() == torch::kFloat32 ? "float32" : "int64";
}

uint32_t crc_of(const std::string& bytes) {
  return static_cast<uint32_t>(
      crc32_z(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
}

// What sampling and the learner index with, checked for each committed episode (a file with a
// recomputed CRC can hold anything): the filled mask is 1 on its real steps, terminated is 0/1,
// and every action is one of the kNumActions.
void check_episodes(const EpisodeBatch& data, const BufferRing& ring, const std::string& path) {
  for (size_t i = 0; i < ring.slots.size(); ++i) {
    const int64_t slot = ring.slots[i], length = ring.lengths[i];
    const torch::Tensor actions = data.actions[slot].narrow(0, 0, length);
    const torch::Tensor terminated = data.terminated[slot];
    std::string bad;
    if (!data.filled[slot].narrow(0, 0, length).eq(1).all().item<bool>())
      bad = "its filled mask is not 1 on its " + std::to_string(length) + " steps";
    else if (!terminated.eq(0).logical_or(terminated.eq(1)).all().item<bool>())
      bad = "terminated holds values other than 0 and 1";
    else if (!actions.ge(0).logical_and(actions.lt(kNumActions)).all().item<bool>())
      bad = "an action is outside [0, " + std::to_string(kNumActions) + ")";
    if (!bad.empty())
      throw ConfigError(path + ": buffer checkpoint is damaged (the episode in slot " +
                        std::to_string(slot) + ": " + bad + ")");
  }
}

}  // namespace

std::string encode_buffer(const EpisodeBatch& data, const BufferRing& ring) {
  nlohmann::json fields = nlohmann::json::array();
  std::string body;
  for (const auto& f : EpisodeBatch::fields()) {
    const torch::Tensor& x = data.*f.member;
    TORCH_CHECK(x.is_contiguous() && x.device().is_cpu(), "buffer tensor ", f.name,
                " must be contiguous on the CPU");
    int64_t byte_columns = 0;
    if (x.scalar_type() == torch::kFloat32)
      encode_field<float>(x, ring, f.per_observation, body, byte_columns);
    else
      encode_field<int64_t>(x, ring, f.per_observation, body, byte_columns);
    std::vector<int64_t> shape(x.sizes().begin(), x.sizes().end());
    fields.push_back({{"name", f.name},
                      {"shape", shape},
                      {"dtype", dtype_name(x)},
                      {"byte_columns", byte_columns}});
  }
  const nlohmann::json header = {{"fields", fields},          {"next", ring.next},
                                 {"size", ring.size},         {"slots", ring.slots},
                                 {"lengths", ring.lengths},   {"body_bytes", body.size()},
                                 {"body_crc32", crc_of(body)}};
  return std::string(kMagic) + header.dump() + "\n" + deflate_bytes(body);
}

BufferRing decode_buffer(const std::string& bytes, EpisodeBatch& data, const std::string& path) {
  const size_t magic = sizeof(kMagic) - 1;
  if (bytes.compare(0, magic, kMagic) != 0)
    throw ConfigError(path + ": not a buffer checkpoint (it does not start with AREQBUF2)");
  const size_t eol = bytes.find('\n', magic);
  if (eol == std::string::npos) throw ConfigError(path + ": buffer checkpoint is truncated");
  nlohmann::json h;
  BufferRing ring;
  size_t body_size = 0;
  uint32_t crc = 0;
  try {
    h = nlohmann::json::parse(bytes.substr(magic, eol - magic));
    ring.next = json_integer<int64_t>(h.at("next"), "next");
    ring.size = json_integer<int64_t>(h.at("size"), "size");
    ring.slots = json_integers<int64_t>(h.at("slots"), "slots");
    ring.lengths = json_integers<int64_t>(h.at("lengths"), "lengths");
    body_size = json_integer<uint64_t>(h.at("body_bytes"), "body_bytes");
    crc = json_integer<uint32_t>(h.at("body_crc32"), "body_crc32");
  } catch (const std::exception& e) {  // nlohmann's errors and json_integer's
    throw ConfigError(path + ": buffer checkpoint header is damaged (" + std::string(e.what()) +
                      ")");
  }
  const int64_t C = data.actions.size(0), T = data.actions.size(1);
  if (ring.slots.size() != ring.lengths.size() || ring.size != int64_t(ring.slots.size()) ||
      ring.next < 0 || ring.next >= C)
    throw ConfigError(path + ": buffer checkpoint header is inconsistent");
  for (size_t i = 0; i < ring.slots.size(); ++i)
    if (ring.slots[i] < 0 || ring.slots[i] >= C || ring.lengths[i] < 1 || ring.lengths[i] > T ||
        (i > 0 && ring.slots[i] <= ring.slots[i - 1]))
      throw ConfigError(path + ": buffer checkpoint header is inconsistent (slot " +
                        std::to_string(ring.slots[i]) + ", length " +
                        std::to_string(ring.lengths[i]) + " in a buffer of " + std::to_string(C) +
                        " episodes of at most " + std::to_string(T) + " steps)");
  // The most the body can hold for these slots (every column a raw word): checked before the
  // inflate allocates body_bytes, which the CRC does not cover.
  uint64_t body_max = 0;
  for (const auto& f : EpisodeBatch::fields()) {
    const torch::Tensor& x = data.*f.member;
    const uint64_t cols = static_cast<uint64_t>(x.numel() / (x.size(0) * x.size(1)));
    uint64_t rows = 0;
    for (size_t i = 0; i < ring.slots.size(); ++i) rows += real_steps(ring, i, f.per_observation);
    body_max += cols + rows * cols * x.element_size();
  }
  if (body_size > body_max)
    throw ConfigError(path + ": buffer checkpoint is damaged ('body_bytes' is " +
                      std::to_string(body_size) + ", expected at most " + std::to_string(body_max) +
                      " for its " + std::to_string(ring.size) + " episodes)");
  const std::string body = inflate_bytes(bytes.substr(eol + 1), body_size, path);
  if (crc_of(body) != crc) throw ConfigError(path + ": buffer checkpoint is damaged (CRC-32)");

  size_t at = 0;
  const nlohmann::json specs = h.value("fields", nlohmann::json());
  if (!specs.is_array() || specs.size() != EpisodeBatch::fields().size())
    throw ConfigError(path + ": buffer checkpoint holds other fields than this build's");
  size_t k = 0;
  for (const auto& f : EpisodeBatch::fields()) {
    torch::Tensor& x = data.*f.member;
    std::vector<int64_t> shape(x.sizes().begin(), x.sizes().end());
    const auto& spec = specs[k++];
    // An entry of any JSON kind (value() would throw a type_error on a non-string name).
    auto entry = [&](const char* key) {
      return spec.is_object() && spec.contains(key) ? spec.at(key) : nlohmann::json();
    };
    if (entry("name") != f.name || entry("shape") != nlohmann::json(shape))
      throw ConfigError(path + ": buffer checkpoint's " + f.name + " has shape " +
                        entry("shape").dump() + ", this run's is " + nlohmann::json(shape).dump() +
                        " (another scenario or buffer_size?)");
    if (entry("dtype") != dtype_name(x))
      throw ConfigError(path + ": buffer checkpoint's " + f.name + " has dtype " +
                        entry("dtype").dump() + ", this build's is " + dtype_name(x));
    if (x.scalar_type() == torch::kFloat32)
      decode_field<float>(x, ring, f.per_observation, body, at, path);
    else
      decode_field<int64_t>(x, ring, f.per_observation, body, at, path);
  }
  if (at != body.size()) throw ConfigError(path + ": buffer checkpoint has trailing bytes");
  check_episodes(data, ring, path);
  return ring;
}

}  // namespace areq
