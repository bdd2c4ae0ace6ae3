// `areq sweep archive` (sweep/sweep_archive.h, docs/cluster.md "Archiving").
#include "sweep/sweep_archive.h"

#include <filesystem>

#include "common/file_io.h"
#include "env/scenario.h"
#include "sweep/run_folder.h"
#include "sweep/sweep_store.h"
#include "viz/run_provenance.h"

namespace areq {

namespace fs = std::filesystem;

std::vector<std::string> archived_run_files(int64_t eval_episodes) {
  std::vector<std::string> files = {"config.yaml", "metrics.csv", "final_eval.json",
                                    kProvenanceFile, kAttemptsFile};
  if (eval_episodes > 0) files.push_back(eval_file_name(eval_episodes));
  files.push_back(kDoneMarker);
  return files;
}

ArchiveResult archive_sweep(const std::string& sweep_dir, const std::string& dest) {
  std::error_code ec;
  if (fs::exists(dest) && fs::equivalent(sweep_dir, dest, ec))
    throw ConfigError("sweep archive: --out " + dest + " is the sweep folder itself");
  const SweepFile sweep = read_sweep_json(sweep_dir);
  SweepFile archived_sweep = sweep;
  if (fs::exists(sweep_json_path(dest))) archived_sweep = merge_sweep(read_sweep_json(dest), sweep);

  fs::create_directories(dest, ec);
  if (ec) throw_io_error("cannot create the folder", dest, ec.value());
  ArchiveResult result;
  for (const SweepRun& r : sweep.runs) {
    const std::string from = run_dir_of(sweep_dir, r.name);
    if (!run_complete(from, sweep.eval_episodes)) {
      result.incomplete.push_back(r.name);
      continue;
    }
    const std::string to = run_dir_of(dest, r.name);
    // A DONE left by an earlier archive goes first, so a copy cut short below is not complete.
    fs::remove(fs::path(to) / kDoneMarker, ec);
    fs::create_directories(to, ec);
    if (ec) throw_io_error("cannot create the folder", to, ec.value());
    for (const std::string& name : archived_run_files(sweep.eval_episodes)) {
      const fs::path source = fs::path(from) / name;
      if (!fs::exists(source)) continue;
      write_file_atomically((fs::path(to) / name).string(), read_file(source.string()));
    }
    result.archived.push_back(r.name);
  }
  write_sweep_json(dest, archived_sweep);
  return result;
}

}  // namespace areq
