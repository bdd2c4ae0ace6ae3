// buffer.bin under damage (learn/buffer_checkpoint.h; docs/training.md "`buffer.bin` under
// damage"): a fixed-seed mutation sweep over a real checkpoint. Every header value is
// replaced by values of the wrong kind and range, and the body is mutated and then sealed again
// with a correct size and CRC-32, so the decoder meets contents the CRC cannot catch. Each load
// must either succeed with a buffer the learner can sample (every filled step real, every action
// one of the five) or fail with a ConfigError naming the file; anything else (another exception
// type, a crash, an out-of-bounds access when built with -fsanitize=address) is a bug.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <typeinfo>
#include <vector>

#include "common/files.h"
#include "env/rng.h"
#include "env/scenario.h"
#include "learn/episode_buffer.h"
#include "learn/tiny_buffer_spec.h"

namespace areq {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A buffer of capacity 4 holding three episodes of lengths 1, 4 and 2, with observation values
// that need every column class (bits, bytes, raw words).
EpisodeBuffer filled_buffer(const EnvSpec& s) {
  EpisodeBuffer buffer(s, 4);
  const int lengths[] = {1, 4, 2};
  for (int id = 0; id < 3; ++id) {
    const int64_t slot = buffer.reserve();
    for (int t = 0; t <= lengths[id]; ++t) {
      std::vector<float> local_map(s.n_agents * s.local_map_size(), float((id + t) % 2));
      std::vector<float> local_goals(s.n_agents * s.local_goals_size(), float(7 * id + t));
      std::vector<int32_t> count(s.n_agents, id);
      std::vector<float> goal_dist(s.n_agents * s.goal_dist_size(), 0.25f * (id + t));
      std::vector<float> state(s.state_size(), -1.5f * t);
      buffer.write_obs(slot, t,
                       StepView{local_map.data(), local_goals.data(), count.data(),
                                goal_dist.data(), state.data()});
    }
    for (int t = 0; t < lengths[id]; ++t) {
      std::vector<int32_t> actions(s.n_agents, (id + t) % 5);
      buffer.write_step(slot, t, actions.data(), 0.5f * t, t == lengths[id] - 1);
    }
    buffer.commit(slot, lengths[id]);
  }
  return buffer;
}

struct Parts {
  json header;
  std::string body;  // inflated
};

Parts split(const std::string& file) {
  const size_t magic = 9, eol = file.find('\n', magic);
  Parts p{json::parse(file.substr(magic, eol - magic)), {}};
  const std::string deflated = file.substr(eol + 1);
  p.body.resize(p.header.at("body_bytes").get<size_t>());
  uLongf size = p.body.size();
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(p.body.data()), &size,
                       reinterpret_cast<const Bytef*>(deflated.data()), deflated.size()),
            Z_OK);
  return p;
}

// The file for `header` and `body`; with `seal`, body_bytes and body_crc32 are set to the body's.
std::string join(json header, const std::string& body, bool seal) {
  if (seal) {
    header["body_bytes"] = body.size();
    header["body_crc32"] =
        crc32_z(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(body.data()), body.size());
  }
  uLongf size = compressBound(body.size());
  std::string deflated(size, '\0');
  EXPECT_EQ(compress2(reinterpret_cast<Bytef*>(deflated.data()), &size,
                      reinterpret_cast<const Bytef*>(body.data()), body.size(), 1),
            Z_OK);
  deflated.resize(size);
  return "AREQBUF2\n" + header.dump() + "\n" + deflated;
}

// Loads `bytes` into a fresh buffer of the spec's shapes. Returns "" on success, after checking
// that the loaded buffer samples only real steps and valid actions; else the ConfigError's text.
// Any other exception fails the test with `what`.
std::string load_outcome(const EnvSpec& s, const fs::path& path, const std::string& bytes,
                         const std::string& what) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  EpisodeBuffer b(s, 4);
  try {
    b.load(path.string());
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path.string()), std::string::npos) << what << ": " << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": " << typeid(e).name() << ": " << e.what();
    return "other exception";
  }
  if (b.size() > 0) {
    Rng rng(7);
    const EpisodeBatch batch = b.sample(b.size(), rng);
    const torch::Tensor filled = batch.filled.to(torch::kBool);
    const torch::Tensor actions =
        batch.actions.masked_select(filled.unsqueeze(-1).expand_as(batch.actions));
    EXPECT_TRUE(actions.ge(0).logical_and(actions.lt(kNumActions)).all().item<bool>()) << what;
    EXPECT_GT(filled.sum().item<int64_t>(), 0) << what;
  }
  return "";
}

// The values each header entry is replaced by: negative, zero, past every bound, fractional,
// out of int64 range, and of the wrong JSON kind.
std::vector<json> hostile_values() {
  return {json(-1),      json(0),          json(1),        json(5),   json(1000000000000LL),
          json(9.5),     json(1e300),      json(-0.0),     json("7"), json(nullptr),
          json::array(), json::array({1}), json::object(), json(true)};
}

TEST(BufferDamage, EveryHeaderValueReplacedIsLoadedOrNamed) {
  const EnvSpec s = test::tiny_buffer_spec();
  const fs::path path = fs::path(::testing::TempDir()) / "areq_buffer_header_damage.bin";
  filled_buffer(s).save(path.string());
  const Parts good = split(test::read_text(path));
  ASSERT_EQ(load_outcome(s, path, join(good.header, good.body, false), "the intact file"), "");

  // Every leaf of the header (numbers, strings, array entries, the field specs' entries),
  // each replaced by every hostile value and removed, the body's size and CRC left as they
  // were. Only the informational byte_columns may take anything; every other entry must be
  // refused when it is removed or given a value of another JSON kind.
  const json flat = good.header.flatten();
  auto kind = [](const json& v) {
    return v.is_number_integer() ? std::string("integer") : std::string(v.type_name());
  };
  for (auto it = flat.begin(); it != flat.end(); ++it) {
    const std::string pointer = it.key();
    const bool informational = pointer.find("/byte_columns") != std::string::npos;
    for (const json& v : hostile_values()) {
      if (!v.is_primitive()) continue;  // flattened leaves hold primitives only
      json f = flat;
      f[pointer] = v;
      const std::string what = pointer + " = " + v.dump();
      const std::string outcome =
          load_outcome(s, path, join(f.unflatten(), good.body, false), what);
      if (!informational && kind(v) != kind(it.value())) {
        EXPECT_NE(outcome, "") << what << " was loaded";
      }
    }
    json f = flat;
    f.erase(pointer);
    const std::string outcome =
        load_outcome(s, path, join(f.unflatten(), good.body, false), pointer + " removed");
    if (!informational) {
      EXPECT_NE(outcome, "") << pointer << " removed, and the file was loaded";
    }
  }
  // The top-level entries replaced whole (an object or array where a number is expected and the
  // other way round), resealed where the entry is not the seal itself: each must be refused.
  for (const auto& [key, value] : good.header.items())
    for (const json& v : hostile_values()) {
      if (kind(v) == kind(value)) continue;
      json header = good.header;
      header[key] = v;
      const bool seal = key != "body_bytes" && key != "body_crc32";
      EXPECT_NE(load_outcome(s, path, join(header, good.body, seal), key + " = " + v.dump()), "")
          << key << " = " << v.dump() << " was loaded";
    }
  // Values of the right kind but out of range.
  for (const auto& [key, v] :
       std::vector<std::pair<std::string, json>>{{"/next", 4},
                                                 {"/next", -1},
                                                 {"/size", 2},
                                                 {"/slots/1", 0},
                                                 {"/slots/2", 4},
                                                 {"/lengths/0", 0},
                                                 {"/lengths/1", 5},
                                                 {"/fields/0/shape/0", 8},
                                                 {"/body_bytes", 0},
                                                 {"/body_bytes", 1000000000000LL},
                                                 {"/body_crc32", 4294967296LL}}) {
    json f = flat;
    ASSERT_TRUE(f.contains(key)) << key;
    f[key] = v;
    EXPECT_NE(load_outcome(s, path, join(f.unflatten(), good.body, false), key), "")
        << key << " = " << v.dump() << " was loaded";
  }
  fs::remove(path);
}

TEST(BufferDamage, AMutatedBodyWithAValidCrcIsLoadedOrNamed) {
  const EnvSpec s = test::tiny_buffer_spec();
  const fs::path path = fs::path(::testing::TempDir()) / "areq_buffer_body_damage.bin";
  filled_buffer(s).save(path.string());
  const Parts good = split(test::read_text(path));
  Rng rng(20261224);
  int refused = 0;
  const int rounds = 600;
  for (int round = 0; round < rounds; ++round) {
    std::string body = good.body;
    const uint64_t kind = rng.below(4);
    const size_t at = rng.below(body.size());
    std::string what = "round " + std::to_string(round) + ": ";
    if (kind == 0) {  // one byte set to a random value (class bytes, bit lines, raw words)
      body[at] = static_cast<char>(rng.below(256));
      what += "byte " + std::to_string(at) + " set";
    } else if (kind == 1) {  // cut short
      body.resize(at);
      what += "cut to " + std::to_string(at);
    } else if (kind == 2) {  // bytes inserted
      body.insert(at, std::string(1 + rng.below(16), static_cast<char>(rng.below(256))));
      what += "bytes inserted at " + std::to_string(at);
    } else {  // a run of bytes set to 0xff (words become NaNs, actions 255)
      const size_t n = std::min<size_t>(1 + rng.below(32), body.size() - at);
      std::fill(body.begin() + at, body.begin() + at + n, '\xff');
      what += std::to_string(n) + " bytes at " + std::to_string(at) + " set to 0xff";
    }
    const bool was_refused = !load_outcome(s, path, join(good.header, body, true), what).empty();
    // A cut body is always refused: the fields before the cut read as before, and the one it
    // falls in runs out of bytes.
    if (kind == 1) {
      EXPECT_TRUE(was_refused) << what;
    }
    refused += was_refused;
  }
  // Insertions are refused too unless they happen to keep the fields' lengths adding up.
  EXPECT_GT(refused, rounds / 4) << refused << " of " << rounds;
  // Bytes set inside the raw words (observations, rewards) leave a valid buffer, so the
  // sampling checks of load_outcome ran too.
  EXPECT_LT(refused, rounds) << "every mutation was refused";
  fs::remove(path);
}

}  // namespace
}  // namespace areq
