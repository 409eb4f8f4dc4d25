#include "sequence/stats_file.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "scene/yaml_document.h"
#include "spindle/support/atomic_file.h"
#include "support/json.h"

namespace fs = std::filesystem;

namespace spindle {

namespace {

long peakRssKiB() {
  struct rusage ru = {};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}

std::string environment(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

/// The task that ran, as a scheduler names it: its index, the attempt, the job, the host.
std::string taskObject(const RunSummary& run) {
  const std::string restarts = environment("SLURM_RESTART_COUNT");
  std::string job = environment("SLURM_ARRAY_JOB_ID");
  if (job.empty()) job = environment("SLURM_JOB_ID");
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  return "{\"index\": " + (run.taskIndex ? std::to_string(*run.taskIndex) : std::string("null")) +
         ", \"attempt\": " + std::to_string(restarts.empty() ? 0 : std::atoi(restarts.c_str())) +
         ", \"job\": " + (job.empty() ? std::string("null") : json::string(job)) + ", \"host\": " + json::string(host) + "}";
}

const YamlNode* member(const YamlNode& map, const char* key) {
  if (!map.isMap()) return nullptr;
  for (size_t i = 0; i < map.keys.size(); ++i)
    if (map.keys[i]->text == key) return map.items[i].get();
  return nullptr;
}

std::string textOf(const YamlNode* n) { return n && n->isScalar() ? n->text : ""; }
double numberOf(const YamlNode* n) { return n && n->isScalar() ? std::strtod(n->text.c_str(), nullptr) : 0; }

}  // namespace

void writeStatsFile(const std::string& path, const RunSummary& run, const std::vector<FrameRecord>& records) {
  std::string out = "{\n  \"scene\": " + json::string(run.scene) + ",\n  \"threads\": " + std::to_string(run.threads) +
                    ",\n  \"shading_isa\": " + json::string(run.shadingIsa) +
                    ",\n  \"build_seconds\": " + json::number(run.buildSeconds) + ",\n  \"exit_code\": " + std::to_string(run.exitCode) +
                    ",\n  \"peak_rss_kib\": " + std::to_string(peakRssKiB()) + ",\n  \"task\": " + taskObject(run) +
                    (run.error.empty() ? "" : ",\n  \"error\": " + json::string(run.error));
  const AssetStats& a = run.assets;
  if (a.textures > 0)
    out += ",\n  \"textures\": {\"files\": " + std::to_string(a.textures) + ", \"open_seconds\": " + json::number(a.textureSeconds) +
           ", \"bytes\": " + std::to_string(a.textureBytes) + "}";
  if (a.environment)
    out += ",\n  \"environment\": {\"width\": " + std::to_string(a.environmentWidth) + ", \"height\": " +
           std::to_string(a.environmentHeight) + ", \"build_seconds\": " + json::number(a.environmentSeconds) + "}";
  out += ",\n  \"frames\": [";
  for (size_t i = 0; i < records.size(); ++i) {
    const FrameRecord& r = records[i];
    const bool rendered = r.status == FrameRecord::Status::Rendered;
    out += std::string(i ? "," : "") + "\n    {\"frame\": " + std::to_string(r.frame) + ", \"status\": " + json::string(statusName(r.status)) +
           ", \"seconds\": " + json::number(rendered ? r.stats.seconds : 0) +
           ", \"rays_per_second\": " + json::number(rendered ? r.raysPerSecond() : 0);
    if (r.status == FrameRecord::Status::Failed) out += ", \"error\": " + json::string(r.error);
    if (!r.replaced.empty()) out += ", \"replaced\": " + json::string(r.replaced);
    out += "}";
  }
  out += "\n  ]\n}\n";
  writeTextAtomically(path, out);
}

std::vector<StatsFileContents> readStatsFolder(const std::string& folder, std::vector<std::string>& skipped) {
  std::error_code ec;
  std::vector<std::string> names;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".json" && it->is_regular_file(ec)) names.push_back(it->path().string());
  if (ec) throw InputError("--stats-dir: cannot list '" + folder + "': " + ec.message());
  std::sort(names.begin(), names.end());
  std::vector<StatsFileContents> out;
  for (const std::string& name : names) {
    try {
      std::ifstream in(name, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      const auto root = parseYaml(text.str(), name);
      const YamlNode* frames = member(*root, "frames");
      if (!frames || !frames->isSequence()) throw SceneError({name}, "no frames list");
      StatsFileContents c;
      c.path = name;
      c.threads = static_cast<int>(numberOf(member(*root, "threads")));
      c.exitCode = static_cast<int>(numberOf(member(*root, "exit_code")));
      c.error = textOf(member(*root, "error"));
      if (const YamlNode* task = member(*root, "task")) {
        const YamlNode* index = member(*task, "index");
        if (index && index->isScalar() && index->text != "null") c.task = std::atoi(index->text.c_str());
        c.attempt = static_cast<int>(numberOf(member(*task, "attempt")));
        c.job = textOf(member(*task, "job"));
        if (c.job == "null") c.job.clear();
        c.host = textOf(member(*task, "host"));
      }
      for (const auto& f : frames->items) {
        StatsFrame sf;
        sf.frame = static_cast<int>(numberOf(member(*f, "frame")));
        sf.status = textOf(member(*f, "status"));
        sf.seconds = numberOf(member(*f, "seconds"));
        sf.error = textOf(member(*f, "error"));
        sf.replaced = textOf(member(*f, "replaced"));
        c.frames.push_back(std::move(sf));
      }
      out.push_back(std::move(c));
    } catch (const std::exception& e) {
      skipped.push_back(name + ": " + e.what());
    }
  }
  return out;
}

}  // namespace spindle
