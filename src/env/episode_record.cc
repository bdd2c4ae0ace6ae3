// Episode records as JSON lines (DESIGN §2).
#include "env/episode_record.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/file_io.h"
#include "common/json_integer.h"

namespace areq {

using nlohmann::json;

void EpisodeRecorder::start(const GapEnv& env) {
  record_ = EpisodeRecord{};
  record_.seed = env.episode_seed();
  record_.grid = env.grid().to_strings();
  record_.agents = env.agent_cells();
  record_.goals = env.goal_cells();
  record_.fov = env.config().fov;
}

void EpisodeRecorder::add_step(const GapEnv& env, const StepResult& result) {
  StepRecord step;
  step.actions = env.last_actions();
  step.agents = env.agent_cells();
  step.collected = env.last_collected();
  step.collisions = env.last_collisions();
  step.reward = result.reward;
  record_.steps.push_back(std::move(step));
  record_.terminated = result.terminated;
}

void EpisodeRecorder::set_last_q(const float* q, int n_agents, int n_actions) {
  if (record_.steps.empty()) throw std::logic_error("set_last_q: no step recorded yet");
  auto& rows = record_.steps.back().q;
  rows.assign(static_cast<size_t>(n_agents), std::vector<double>(static_cast<size_t>(n_actions)));
  for (int i = 0; i < n_agents; ++i)
    for (int a = 0; a < n_actions; ++a)
      rows[i][a] = std::round(static_cast<double>(q[i * n_actions + a]) * 1e4) / 1e4;
}

namespace {

// A JSON integer that fits an int, else invalid_argument naming `what` and the value as written.
int checked_int(const json& v, const std::string& what) { return json_integer<int>(v, what); }

// Bytes outside printable ASCII as \xNN, so that an error about a binary file is readable text
// (and valid UTF-8 for Python's exceptions).
std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    }
  }
  return out;
}

json cells_to_json(const std::vector<Cell>& cells) {
  json out = json::array();
  for (const Cell& c : cells) out.push_back({c.row, c.col});
  return out;
}

std::vector<Cell> cells_from_json(const json& j, const std::string& key) {
  if (!j.is_array()) throw std::invalid_argument("'" + key + "' must be an array of [row, col]");
  std::vector<Cell> out;
  for (const json& c : j) {
    if (!c.is_array() || c.size() != 2 || !c[0].is_number_integer() || !c[1].is_number_integer())
      throw std::invalid_argument("'" + key + "' holds " + c.dump() + ", expected [row, col]");
    out.push_back(Cell{checked_int(c[0], key), checked_int(c[1], key)});
  }
  return out;
}

const json& field(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) throw std::invalid_argument(std::string("missing key '") + key + "'");
  return *it;
}

}  // namespace

std::string to_json_line(const EpisodeRecord& r) {
  json j;
  j["seed"] = r.seed;
  j["rows"] = r.rows();
  j["cols"] = r.cols();
  j["grid"] = r.grid;
  j["agents"] = cells_to_json(r.agents);
  j["goals"] = cells_to_json(r.goals);
  json steps = json::array();
  for (const StepRecord& s : r.steps) {
    json step = {{"actions", s.actions},
                 {"agents", cells_to_json(s.agents)},
                 {"collected", s.collected},
                 {"collisions", s.collisions},
                 {"reward", s.reward}};
    if (!s.q.empty()) step["q"] = s.q;
    steps.push_back(std::move(step));
  }
  j["steps"] = std::move(steps);
  j["terminated"] = r.terminated;
  if (r.fov > 0) j["fov"] = r.fov;
  return j.dump();
}

EpisodeRecord parse_json_line(const std::string& line, const std::string& where) {
  try {
    const json j = json::parse(line);
    if (!j.is_object()) throw std::invalid_argument("expected a JSON object");
    EpisodeRecord r;
    r.seed = json_integer<uint64_t>(field(j, "seed"), "seed");
    r.grid = field(j, "grid").get<std::vector<std::string>>();
    const int rows = checked_int(field(j, "rows"), "rows"),
              cols = checked_int(field(j, "cols"), "cols");
    if (rows != r.rows() || cols != r.cols())
      throw std::invalid_argument("rows/cols (" + std::to_string(rows) + "x" +
                                  std::to_string(cols) + ") do not match the grid (" +
                                  std::to_string(r.rows()) + "x" + std::to_string(r.cols()) + ")");
    grid_from_strings(r.grid, "grid");  // checks the characters and row lengths
    r.agents = cells_from_json(field(j, "agents"), "agents");
    r.goals = cells_from_json(field(j, "goals"), "goals");
    for (const json& s : field(j, "steps")) {
      StepRecord step;
      step.actions = json_integers<int32_t>(field(s, "actions"), "actions");
      step.agents = cells_from_json(field(s, "agents"), "steps[].agents");
      step.collected = json_integers<int>(field(s, "collected"), "collected");
      step.collisions = json_integers<int>(field(s, "collisions"), "collisions");
      step.reward = field(s, "reward").get<double>();
      if (step.actions.size() != r.agents.size() || step.agents.size() != r.agents.size())
        throw std::invalid_argument("a step has " + std::to_string(step.actions.size()) +
                                    " actions for " + std::to_string(r.agents.size()) + " agents");
      if (auto q = s.find("q"); q != s.end()) {  // optional: only learners' episodes have it
        step.q = q->get<std::vector<std::vector<double>>>();
        if (step.q.size() != r.agents.size())
          throw std::invalid_argument("a step's 'q' has " + std::to_string(step.q.size()) +
                                      " rows for " + std::to_string(r.agents.size()) + " agents");
        for (const auto& row : step.q)
          if (row.size() != static_cast<size_t>(kNumActions))
            throw std::invalid_argument("a step's 'q' row has " + std::to_string(row.size()) +
                                        " values, expected one per action (" +
                                        std::to_string(kNumActions) + ")");
      }
      r.steps.push_back(std::move(step));
    }
    r.terminated = field(j, "terminated").get<bool>();
    if (auto it = j.find("fov"); it != j.end()) {  // optional: older records lack it
      const int fov = checked_int(*it, "fov");
      if (fov < 1 || fov % 2 == 0)
        throw std::invalid_argument("'fov' is " + it->dump() + ", expected an odd integer >= 1");
      r.fov = fov;
    }
    return r;
  } catch (const json::exception& e) {
    throw std::invalid_argument(printable(where + ": not a valid episode record: " + e.what()));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(printable(where + ": not a valid episode record: " + e.what()));
  }
}

std::vector<NumberedRecord> load_numbered_records(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot open episode file '" + path + "'");
  std::vector<NumberedRecord> out;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    out.push_back({parse_json_line(line, path + ":" + std::to_string(line_no)), line_no});
  }
  return out;
}

std::vector<EpisodeRecord> load_records(const std::string& path) {
  std::vector<EpisodeRecord> out;
  for (NumberedRecord& r : load_numbered_records(path)) out.push_back(std::move(r.record));
  return out;
}

JsonlWriter::JsonlWriter(std::string path)
    : path_(std::move(path)), tmp_path_(path_ + ".tmp"), out_(tmp_path_, std::ios::trunc) {
  if (!out_) throw_io_error("cannot write", tmp_path_, errno ? errno : EACCES);
}

JsonlWriter::~JsonlWriter() { discard(); }

void JsonlWriter::discard() {
  if (closed_) return;
  closed_ = true;
  out_.close();
  std::remove(tmp_path_.c_str());
}

void JsonlWriter::write_line(const std::string& line) {
  out_ << line << '\n';
  if (!out_) throw_io_error("write failed on", tmp_path_, errno ? errno : EIO);
}

void JsonlWriter::close() {
  if (closed_) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  const int err = errno;
  out_.close();
  if (!ok) {
    discard();
    throw_io_error("could not finish writing", path_, err ? err : EIO);
  }
  closed_ = true;
  try {
    fsync_path(tmp_path_);
    rename_durably(tmp_path_, path_);
  } catch (...) {
    std::remove(tmp_path_.c_str());
    throw;
  }
}

}  // namespace areq
