// The replay buffer's checkpoint file, buffer.bin (DESIGN §5, §8; docs/training.md "Checkpoints"):
// only the committed episodes, only their real steps, each column stored as one byte when every
// value in it is an integer in [0, 255] (the local maps, the state's maps, goal counts, actions,
// flags) and as raw 4- or 8-byte words otherwise, the whole body deflated (zlib). Lossless:
// decoding gives back every tensor bit for bit, the padding as the zeros it was.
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
