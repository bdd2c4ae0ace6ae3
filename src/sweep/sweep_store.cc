// SWEEP/sweep.json (see sweep_store.h; DESIGN §9).
#include "sweep/sweep_store.h"
#include "common/file_io.h"
#include "common/json_integer.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "env/scenario.h"
#include "env/strings.h"

namespace areq {

namespace fs = std::filesystem;

namespace {

nlohmann::json run_json(const SweepRun& r) {
  return {{"name", r.name},         {"preset", r.preset},       {"seed", r.seed},
          {"scenario", r.scenario}, {"overrides", r.overrides}, {"t_max", r.t_max}};
}

std::string describe(const SweepRun& r) {
  std::string s = "preset " + r.preset + ", seed " + std::to_string(r.seed);
  if (!r.scenario.empty()) s += ", scenario " + r.scenario;
  s += ", t_max " + std::to_string(r.t_max) + ", set [" + join(r.overrides, " ") + "]";
  return s;
}

}  // namespace

std::string sweep_json_path(const std::string& sweep_dir) {
  return (fs::path(sweep_dir) / "sweep.json").string();
}
std::string run_dir_of(const std::string& sweep_dir, const std::string& run_name) {
  return (fs::path(sweep_dir) / run_name).string();
}
std::string log_path_of(const std::string& sweep_dir, const std::string& run_name) {
  return (fs::path(sweep_dir) / "logs" / (run_name + ".log")).string();
}

std::string sweep_json_text(const SweepFile& sweep) {
  nlohmann::json j;
  j["name"] = sweep.name;
  j["scale"] = sweep.scale;
  j["eval_episodes"] = sweep.eval_episodes;
  j["runs"] = nlohmann::json::array();
  for (const SweepRun& r : sweep.runs) j["runs"].push_back(run_json(r));
  j["figures"] = nlohmann::json::array();
  for (const SweepFigure& f : sweep.figures) {
    nlohmann::json labels = nlohmann::json::array();
    for (const auto& [preset, text] : f.labels) labels.push_back({preset, text});
    j["figures"].push_back(
        {{"file", f.file}, {"title", f.title}, {"presets", f.presets}, {"labels", labels}});
  }
  j["claims"] = nlohmann::json::array();
  for (const SweepClaim& c : sweep.claims)
    j["claims"].push_back({{"claim", c.claim},
                           {"kind", c.kind},
                           {"preset", c.preset},
                           {"than", c.than},
                           {"same_steps", c.same_steps}});
  return j.dump(2) + "\n";
}

namespace {

// A run folder or figure file name, used as a path under the sweep folder: it must stay there.
std::string folder_name(const nlohmann::json& v, const std::string& what) {
  const std::string name = v.get<std::string>();
  bool plain = !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos;
  for (char c : name) plain = plain && static_cast<unsigned char>(c) >= 0x20;
  if (!plain)
    throw std::invalid_argument("'" + what + "' is " + v.dump().substr(0, 60) +
                                ", expected a file name inside the sweep folder (no '/', not "
                                "empty, '.' or '..')");
  return name;
}

}  // namespace

SweepFile parse_sweep_json(const std::string& text, const std::string& source) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    SweepFile s;
    s.name = j.at("name").get<std::string>();
    s.scale = j.at("scale").get<std::string>();
    s.eval_episodes = j.contains("eval_episodes")  // absent in older sweep folders
                          ? json_integer<int64_t>(j.at("eval_episodes"), "eval_episodes", 0)
                          : 0;
    for (const auto& r : j.at("runs")) {
      SweepRun run;
      run.name = folder_name(r.at("name"), "name");
      run.preset = r.at("preset").get<std::string>();
      run.seed = json_integer<int64_t>(r.at("seed"), "seed");
      run.scenario = r.at("scenario").get<std::string>();
      run.overrides = r.at("overrides").get<std::vector<std::string>>();
      run.t_max = json_integer<int64_t>(r.at("t_max"), "t_max");
      s.runs.push_back(run);
    }
    for (const auto& f : j.at("figures")) {
      SweepFigure fig;
      fig.file = folder_name(f.at("file"), "file");
      fig.title = f.at("title").get<std::string>();
      fig.presets = f.at("presets").get<std::vector<std::string>>();
      for (const auto& l : f.at("labels"))
        fig.labels.emplace_back(l.at(0).get<std::string>(), l.at(1).get<std::string>());
      s.figures.push_back(fig);
    }
    if (j.contains("claims"))  // absent in older sweep folders
      for (const auto& c : j.at("claims")) {
        SweepClaim claim;
        claim.claim = c.at("claim").get<std::string>();
        claim.kind = c.at("kind").get<std::string>();
        claim.preset = c.at("preset").get<std::string>();
        claim.than = c.at("than").get<std::vector<std::string>>();
        claim.same_steps = c.at("same_steps").get<bool>();
        s.claims.push_back(claim);
      }
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(source + ": not a sweep description (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {  // json_integer: a number out of range
    throw ConfigError(source + ": not a sweep description (" + e.what() + ")");
  }
}

SweepFile read_sweep_json(const std::string& sweep_dir) {
  const std::string path = sweep_json_path(sweep_dir);
  std::ifstream in(path);
  if (!in)
    throw ConfigError("no sweep description " + path +
                      " (is this a sweep folder? `areq sweep run --out DIR` writes it)");
  std::stringstream text;
  text << in.rdbuf();
  return parse_sweep_json(text.str(), path);
}

void write_sweep_json(const std::string& sweep_dir, const SweepFile& sweep) {
  write_file_atomically(sweep_json_path(sweep_dir), sweep_json_text(sweep));
}

namespace {
// The run without the settings a resume may change (threads, device, plots): those do not
// define the run, so a sweep may be continued with other ones.
SweepRun defining_settings(SweepRun r) {
  std::vector<std::string> kept;
  for (const std::string& o : r.overrides)
    if (!is_resume_override(o)) kept.push_back(o);
  r.overrides = kept;
  return r;
}
}  // namespace

SweepFile merge_sweep(const SweepFile& existing, const SweepFile& added) {
  SweepFile merged = existing;
  merged.name = added.name;
  merged.scale = added.scale;
  merged.figures = added.figures;
  merged.claims = added.claims;
  merged.eval_episodes = added.eval_episodes;
  for (const SweepRun& r : added.runs) {
    bool found = false;
    for (SweepRun& old : merged.runs) {
      if (old.name != r.name) continue;
      found = true;
      if (run_json(defining_settings(old)) != run_json(defining_settings(r)))
        throw ConfigError("the sweep folder already has a run " + r.name +
                          " with other settings (" + describe(old) + "; now " + describe(r) +
                          "): use another --out, or remove that run folder and its entry");
      old = r;  // the same run; its thread and device settings are the latest command's
    }
    if (!found) merged.runs.push_back(r);
  }
  return merged;
}

const SweepRun& find_run(const SweepFile& sweep, const std::string& name) {
  for (const SweepRun& r : sweep.runs)
    if (r.name == name) return r;
  std::vector<std::string> names;
  for (const SweepRun& r : sweep.runs) names.push_back(r.name);
  throw ConfigError("the sweep has no run '" + name + "' (runs: " + join(names) + ")");
}

}  // namespace areq
