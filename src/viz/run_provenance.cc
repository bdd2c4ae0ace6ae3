// Reading a run folder's provenance.json (see run_provenance.h).
#include "viz/run_provenance.h"

#include <filesystem>

#include "common/file_io.h"
#include "env/scenario.h"  // ConfigError

namespace areq {

std::vector<nlohmann::json> read_provenance(const std::string& run_dir) {
  const std::filesystem::path path = std::filesystem::path(run_dir) / kProvenanceFile;
  if (!std::filesystem::exists(path)) return {};
  nlohmann::json j = nlohmann::json::parse(read_file(path.string()), nullptr, false);
  if (!j.is_array())
    throw ConfigError(path.string() + " is not a JSON array of build entries (damaged?)");
  std::vector<nlohmann::json> entries;
  for (const nlohmann::json& e : j) {
    if (!e.is_object())
      throw ConfigError(path.string() + " holds an entry that is not a JSON object: " + e.dump());
    entries.push_back(e);
  }
  return entries;
}

std::string build_text(const nlohmann::json& entry) {
  const auto text = [&](const char* key) {
    return entry.contains(key) && entry[key].is_string() ? entry[key].get<std::string>()
                                                         : std::string();
  };
  std::string commit = text("commit");
  if (commit.empty()) return "unknown";
  if (commit.size() > 10) commit = commit.substr(0, 10);
  if (entry.value("commit_dirty", false)) commit += "+dirty";
  const std::string type = text("build_type");
  return type.empty() ? commit : commit + " " + type;
}

}  // namespace areq
