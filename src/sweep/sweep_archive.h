// `areq sweep archive`: a copy of a sweep folder that holds what its report is drawn from and
// nothing else (docs/cluster.md "Archiving"): sweep.json, and of each complete run its
// config.yaml, metrics.csv, eval_N.csv, final_eval.json, sweep_attempts.jsonl and DONE marker,
// without checkpoints, replay buffers or replays. A few tens of kB per run, so that a sweep's
// results outlive a purged scratch disk or a machine that is handed back, and can be kept in git.
// The archive is itself a sweep folder: `sweep report` and `sweep status` read it, and
// `sweep run --out ARCHIVE` skips its runs as done and trains the others there (DESIGN §9).
#pragma once

#include <string>
#include <vector>

namespace areq {

struct ArchiveResult {
  std::vector<std::string> archived;    // complete runs, copied
  std::vector<std::string> incomplete;  // runs of sweep.json that are not complete, left out
};

// The files of a complete run that an archive keeps (those that exist), DONE last.
std::vector<std::string> archived_run_files(int64_t eval_episodes);

// Copies SWEEP_DIR's sweep.json and complete runs into DEST (created when missing). A run
// already in DEST is replaced file by file; DONE is written after the other files, each by a
// temporary name and a rename, so a copy cut short is never a complete run. DEST's sweep.json
// is SWEEP_DIR's merged into any sweep.json DEST already holds. ConfigError when SWEEP_DIR
// has no sweep.json or DEST is SWEEP_DIR; IoError naming the file when a copy fails.
ArchiveResult archive_sweep(const std::string& sweep_dir, const std::string& dest);

}  // namespace areq
