// buffer.bin: compact, lossless replay-buffer checkpoints (DESIGN §5, §8).
#include "learn/buffer_checkpoint.h"

#include <zlib.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "env/scenario.h"  // ConfigError

namespace areq {

namespace {

constexpr char kMagic[] = "AREQBUF2\n";

// Row indices (into the tensor viewed as [C * steps, cols]) of the committed episodes' real
// rows: steps 0..length for observations, 0..length-1 for transitions.
torch::Tensor filled_rows(const BufferRing& ring, int64_t steps, bool per_observation) {
  std::vector<int64_t> rows;
  for (size_t i = 0; i < ring.slots.size(); ++i) {
    const int64_t n = ring.lengths[i] + (per_observation ? 1 : 0);
    for (int64_t t = 0; t < n; ++t) rows.push_back(ring.slots[i] * steps + t);
  }
  return torch::tensor(rows, torch::kInt64);
}

torch::Tensor as_rows(const torch::Tensor& x) { return x.reshape({x.size(0) * x.size(1), -1}); }

// Columns whose every value is an integer in [0, 255] (and not -0.0): stored as bytes.
torch::Tensor byte_columns(const torch::Tensor& rows) {
  if (rows.size(0) == 0) return torch::ones({rows.size(1)}, torch::kBool);
  if (rows.is_floating_point())
    return ((rows == rows.round()) & (rows >= 0) & (rows <= 255) & ~torch::signbit(rows)).all(0);
  return ((rows >= 0) & (rows <= 255)).all(0);
}

std::string tensor_bytes(const torch::Tensor& x) {
  const torch::Tensor c = x.contiguous();
  return std::string(static_cast<const char*>(c.data_ptr()), c.numel() * c.element_size());
}

void bytes_into(const std::string& body, size_t& at, torch::Tensor& x, const std::string& path) {
  const size_t n = static_cast<size_t>(x.numel() * x.element_size());
  if (at + n > body.size()) throw ConfigError(path + ": buffer checkpoint is truncated");
  std::memcpy(x.data_ptr(), body.data() + at, n);
  at += n;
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

uint32_t crc_of(const std::string& bytes) {
  return static_cast<uint32_t>(
      crc32_z(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
}

}  // namespace

std::string encode_buffer(const EpisodeBatch& data, const BufferRing& ring) {
  nlohmann::json fields = nlohmann::json::array();
  std::string body;
  for (const auto& f : EpisodeBatch::fields()) {
    const torch::Tensor& x = data.*f.member;
    const torch::Tensor rows =
        as_rows(x).index_select(0, filled_rows(ring, x.size(1), f.per_observation));
    const torch::Tensor small = byte_columns(rows);
    const torch::Tensor small_idx = small.nonzero().flatten();
    const torch::Tensor wide_idx = (~small).nonzero().flatten();
    body += tensor_bytes(small.to(torch::kUInt8));
    body += tensor_bytes(rows.index_select(1, small_idx).to(torch::kUInt8));
    body += tensor_bytes(rows.index_select(1, wide_idx));
    std::vector<int64_t> shape(x.sizes().begin(), x.sizes().end());
    fields.push_back({{"name", f.name},
                      {"shape", shape},
                      {"dtype", x.scalar_type() == torch::kFloat32 ? "float32" : "int64"},
                      {"byte_columns", small_idx.numel()}});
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
    ring.next = h.at("next").get<int64_t>();
    ring.size = h.at("size").get<int64_t>();
    ring.slots = h.at("slots").get<std::vector<int64_t>>();
    ring.lengths = h.at("lengths").get<std::vector<int64_t>>();
    body_size = h.at("body_bytes").get<size_t>();
    crc = h.at("body_crc32").get<uint32_t>();
  } catch (const nlohmann::json::exception& e) {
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
  if (body_size > (size_t(1) << 40)) throw ConfigError(path + ": buffer checkpoint is damaged");
  const std::string body = inflate_bytes(bytes.substr(eol + 1), body_size, path);
  if (crc_of(body) != crc) throw ConfigError(path + ": buffer checkpoint is damaged (CRC-32)");

  size_t at = 0;
  const auto& specs = h.at("fields");
  if (!specs.is_array() || specs.size() != EpisodeBatch::fields().size())
    throw ConfigError(path + ": buffer checkpoint holds other fields than this build's");
  size_t k = 0;
  for (const auto& f : EpisodeBatch::fields()) {
    torch::Tensor& x = data.*f.member;
    std::vector<int64_t> shape(x.sizes().begin(), x.sizes().end());
    const auto& spec = specs[k++];
    if (spec.value("name", "") != f.name || spec.value("shape", std::vector<int64_t>{}) != shape)
      throw ConfigError(path + ": buffer checkpoint's " + f.name + " has shape " +
                        spec.value("shape", nlohmann::json::array()).dump() + ", this run's is " +
                        nlohmann::json(shape).dump() + " (another scenario or buffer_size?)");
    const torch::Tensor rows_idx = filled_rows(ring, x.size(1), f.per_observation);
    const int64_t nrows = rows_idx.numel();
    torch::Tensor view = as_rows(x);
    const int64_t cols = view.size(1);
    torch::Tensor small = torch::empty({cols}, torch::kUInt8);
    bytes_into(body, at, small, path);
    const torch::Tensor small_idx = small.to(torch::kBool).nonzero().flatten();
    const torch::Tensor wide_idx = (small == 0).nonzero().flatten();
    torch::Tensor narrow = torch::empty({nrows, small_idx.numel()}, torch::kUInt8);
    torch::Tensor wide = torch::empty({nrows, wide_idx.numel()}, x.options());
    bytes_into(body, at, narrow, path);
    bytes_into(body, at, wide, path);
    torch::Tensor rows = torch::empty({nrows, cols}, x.options());
    rows.index_copy_(1, small_idx, narrow.to(x.scalar_type()));
    rows.index_copy_(1, wide_idx, wide);
    for (int64_t slot : ring.slots) x[slot].zero_();  // the padding, as commit() left it
    view.index_copy_(0, rows_idx, rows);
  }
  if (at != body.size()) throw ConfigError(path + ": buffer checkpoint has trailing bytes");
  return ring;
}

}  // namespace areq
