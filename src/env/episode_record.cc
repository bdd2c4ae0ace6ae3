// Episode records as JSON lines (DESIGN §2).
#include "env/episode_record.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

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
    out.push_back(Cell{c[0].get<int>(), c[1].get<int>()});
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
    r.seed = field(j, "seed").get<uint64_t>();
    r.grid = field(j, "grid").get<std::vector<std::string>>();
    const int rows = field(j, "rows").get<int>(), cols = field(j, "cols").get<int>();
    if (rows != r.rows() || cols != r.cols())
      throw std::invalid_argument("rows/cols (" + std::to_string(rows) + "x" +
                                  std::to_string(cols) + ") do not match the grid (" +
                                  std::to_string(r.rows()) + "x" + std::to_string(r.cols()) + ")");
    grid_from_strings(r.grid, "grid");  // checks the characters and row lengths
    r.agents = cells_from_json(field(j, "agents"), "agents");
    r.goals = cells_from_json(field(j, "goals"), "goals");
    for (const json& s : field(j, "steps")) {
      StepRecord step;
      step.actions = field(s, "actions").get<std::vector<int32_t>>();
      step.agents = cells_from_json(field(s, "agents"), "steps[].agents");
      step.collected = field(s, "collected").get<std::vector<int>>();
      step.collisions = field(s, "collisions").get<std::vector<int>>();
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
    if (auto it = j.find("fov"); it != j.end()) {  // optional: records before session 6 lack it
      if (!it->is_number_integer() || it->get<int>() < 1 || it->get<int>() % 2 == 0)
        throw std::invalid_argument("'fov' is " + it->dump() + ", expected an odd integer >= 1");
      r.fov = it->get<int>();
    }
    return r;
  } catch (const json::exception& e) {
    throw std::invalid_argument(where + ": not a valid episode record: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": not a valid episode record: " + e.what());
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
  if (!out_) throw std::runtime_error("cannot write '" + tmp_path_ + "'");
}

JsonlWriter::~JsonlWriter() {
  try {
    close();
  } catch (...) {
  }
}

void JsonlWriter::write_line(const std::string& line) {
  out_ << line << '\n';
  if (!out_) throw std::runtime_error("write to '" + tmp_path_ + "' failed");
}

void JsonlWriter::close() {
  if (closed_) return;
  closed_ = true;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || std::rename(tmp_path_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error("could not finish writing '" + path_ + "'");
}

}  // namespace areq
