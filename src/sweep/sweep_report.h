// The end of a sweep (DESIGN §9; ICCAS 2023 fig. 3 for configs/sweeps/fig3.yaml): each figure of
// the sweep description drawn from the finished runs of its presets (`areq plot`'s curves, with
// the figure's title and legend labels), SWEEP/summary.md (`areq summary` of every finished
// run) and, when the sweep file has claims, SWEEP/claims.md (sweep/claims.h). Run by the local
// backend when its runs end and by the Slurm backend's dependent job.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "sweep/sweep_store.h"

namespace areq {

// The finished run folders of the sweep (run_complete: DONE, and evaluated when the sweep has
// eval_episodes) whose preset is one of `presets` (all presets when empty), in the sweep's run
// order. With eval_episodes the figures and the summary read each run's eval_N.csv.
std::vector<std::string> finished_runs(const std::string& sweep_dir, const SweepFile& sweep,
                                       const std::vector<std::string>& presets);

// Draws the figures, summary.md and claims.md; prints "figure: FILE" and "summary: FILE" lines,
// the summary, then "claims: FILE" and one line per claim with its verdict. A figure none of whose
// presets has a finished run is skipped; a sweep without figures gets SWEEP/curves.png of every
// preset. Returns 0, or 1 when no run has finished.
int write_report(const std::string& sweep_dir, std::ostream& out,
                 const std::string& gnuplot = "gnuplot");

}  // namespace areq
