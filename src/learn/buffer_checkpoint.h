// The replay buffer's checkpoint file, buffer.bin (DESIGN §5, §8; docs/training.md "Run folders,
// checkpoints, resume"): only the committed episodes, only their real steps, each column stored
// as one bit when every value in it is 0 or 1 (the local maps, the state's maps, flags), as one
// byte when every value is an integer in [0, 255] (goal counts, actions), and as raw 4- or 8-byte
// words otherwise, the whole body deflated (zlib, level 1). Lossless: decoding gives back every
// tensor bit for bit, the padding as the zeros it was.
//
// Layout: "AREQBUF2\n", a JSON header line (shapes, ring counters, slots and lengths, the body's
// CRC-32 and sizes), then the deflated body. Host byte order (x86-64 and arm64 little-endian).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "learn/episode_buffer.h"

namespace areq {

// The ring's bookkeeping beside the tensors.
struct BufferRing {
  int64_t next = 0, size = 0;
  std::vector<int64_t> slots;    // the committed slots, ascending
  std::vector<int64_t> lengths;  // each one's episode length (real steps)
};

// `data` holds the buffer's tensors [C, T+1 or T, ...] (EpisodeBatch::fields()).
std::string encode_buffer(const EpisodeBatch& data, const BufferRing& ring);
// Fills `data` (already allocated with the buffer's shapes) from the file bytes and returns the
// ring. Any mismatch or damage is a ConfigError naming `path`.
BufferRing decode_buffer(const std::string& bytes, EpisodeBatch& data, const std::string& path);

}  // namespace areq
