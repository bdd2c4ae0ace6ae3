// A run folder's provenance.json (docs/training.md "Run folders, checkpoints, resume"): a JSON
// array with one entry per start of `areq train` on the folder (the first start and every
// resume), each saying which build ran it and where: the areq version,
// the commit and whether the tree differed from it, the build type and compiler, the LibTorch
// headers it was compiled against and the libtorch library it loaded, the host's CPU and core
// count, and the thread counts the run used. Written by run/provenance.h; read here without
// LibTorch, for `sweep status` and `summary`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace areq {

inline constexpr const char* kProvenanceFile = "provenance.json";

// The entries of RUN/provenance.json; empty when the file does not exist (a run trained by a
// build before provenance was written). Throws ConfigError naming the file when it is not a
// JSON array of objects.
std::vector<nlohmann::json> read_provenance(const std::string& run_dir);

// One short text for the build of an entry: the commit's first 10 characters, "+dirty" when the
// tree differed, and the build type, e.g. "9a49ba1c2d Release"; "unknown" when absent.
std::string build_text(const nlohmann::json& entry);

}  // namespace areq
