// Episode records (DESIGN §2): one JSON object per episode, one episode per line of a .jsonl
// file, holding the map, the start positions and every step's actions, resulting positions,
// collected goal ids, colliding agent ids and reward, and the scenario's field-of-view side
// (optional key "fov", for the replays' field-of-view overlay), and, for episodes a learner
// played, each agent's Q-values for the action it chose from (optional key "q"). Replays, the
// viewer and independent checks read them.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "env/gap_env.h"

namespace areq {

struct StepRecord {
  std::vector<int32_t> actions;
  std::vector<Cell> agents;  // positions after the step
  std::vector<int> collected;
  std::vector<int> collisions;
  double reward = 0.0;
  // Optional: per agent, the Q-values (the ensemble mean, one per action) the agent chose this
  // step's action from; empty where nobody recorded them (random or planner episodes).
  std::vector<std::vector<double>> q;
};

struct EpisodeRecord {
  uint64_t seed = 0;
  std::vector<std::string> grid;  // '#' wall, '.' free
  std::vector<Cell> agents;       // start positions
  std::vector<Cell> goals;
  std::vector<StepRecord> steps;
  bool terminated = false;
  int fov = 0;  // the scenario's field-of-view side; 0 where the record does not say (older files)

  int rows() const { return static_cast<int>(grid.size()); }
  int cols() const { return grid.empty() ? 0 : static_cast<int>(grid[0].size()); }
};

// Builds a record while an episode runs: start() right after reset, add_step() after each step.
class EpisodeRecorder {
 public:
  void start(const GapEnv& env);
  void add_step(const GapEnv& env, const StepResult& result);
  // Sets the Q-values of the step added last: `q` holds n_agents rows of n_actions floats. Values
  // are rounded to 1e-4, enough to read and compare them, so records stay small.
  void set_last_q(const float* q, int n_agents, int n_actions);
  const EpisodeRecord& record() const { return record_; }

 private:
  EpisodeRecord record_;
};

// One line of JSON, without the newline.
std::string to_json_line(const EpisodeRecord& record);
// Parses one line; throws std::invalid_argument naming `where` on malformed input.
EpisodeRecord parse_json_line(const std::string& line, const std::string& where);
// A record and the 1-based line of the .jsonl file it came from.
struct NumberedRecord {
  EpisodeRecord record;
  int line = 0;
};
// Reads every record of a .jsonl file (blank lines skipped); errors name the file and the line.
std::vector<NumberedRecord> load_numbered_records(const std::string& path);
std::vector<EpisodeRecord> load_records(const std::string& path);

// Appends lines to a .jsonl file safely: everything is written to `path + ".tmp"`, which close()
// fsyncs and renames onto `path`; a writer destroyed without close() (an error, a stop signal)
// removes its temporary file, so an interrupted command leaves neither a half-written nor an
// empty file behind. Write failures are IoErrors naming the file.
class JsonlWriter {
 public:
  explicit JsonlWriter(std::string path);
  ~JsonlWriter();  // discards the temporary file if close() was not called
  JsonlWriter(const JsonlWriter&) = delete;
  JsonlWriter& operator=(const JsonlWriter&) = delete;
  void write_line(const std::string& line);
  void close();
  // Removes the temporary file without writing `path` (what the destructor does).
  void discard();

 private:
  std::string path_, tmp_path_;
  std::ofstream out_;
  bool closed_ = false;
};

}  // namespace areq
