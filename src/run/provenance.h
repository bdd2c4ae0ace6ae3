// The writer of a run folder's provenance.json (viz/run_provenance.h says what it holds): one
// entry appended at every start of `areq train` on the folder, after the thread settings are
// applied, so that a run resumed by another build, on another host or with other threads says
// so. The file is replaced atomically (common/file_io.h).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "config/run_config.h"

namespace areq {

// This build and host, and the threads in force now, for a start of `config` at `t_env`.
nlohmann::json provenance_entry(const RunConfig& config, int64_t t_env);

// Appends `entry` to RUN/provenance.json (creating it). A damaged file is refused (ConfigError
// naming it): the entries of earlier starts are not dropped silently.
void append_provenance(const std::string& run_dir, const nlohmann::json& entry);

}  // namespace areq
