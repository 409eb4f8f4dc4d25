// `spindle check`: is every frame of a run on disk, whole, and this scene's? The plan
// render would make (the same options), each frame judged by verifyFrame (frame_check.h),
// and with a job's --stats files and the scheduler's task states, a job report: every
// frame's status, seconds, task, attempt and reason, and the CPU-hours the rest will take.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cli/commands.h"
#include "sequence/stats_file.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/sequence/frame_check.h"
#include "support/json.h"

namespace spindle::cli {

namespace {

/// What the scheduler said of one task (`--task-states`: "TASK STATE [EXIT [NOTE]]"; the
/// note, when given, says why in place of the exit code's meaning).
struct TaskState {
  std::string state, exit, note;
};

std::map<int, TaskState> readTaskStates(const std::string& path) {
  std::map<int, TaskState> out;
  if (path.empty()) return out;
  std::ifstream in(path);
  if (!in) throw InputError("--task-states: cannot read '" + path + "'");
  int lineNumber = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNumber;
    std::istringstream words(line);
    std::string task;
    TaskState s;
    if (!(words >> task) || task[0] == '#') continue;
    words >> s.state >> s.exit;
    std::getline(words >> std::ws, s.note);
    char* end = nullptr;
    const long index = std::strtol(task.c_str(), &end, 10);
    if (*end != 0 || s.state.empty())
      throw UsageError("--task-states " + path + ":" + std::to_string(lineNumber) + ": expected 'TASK STATE [EXIT]', got '" + line + "'");
    out[static_cast<int>(index)] = s;
  }
  return out;
}

/// What Spindle's exit codes mean, for a task's line in the report.
std::string exitMeaning(const std::string& code) {
  if (code == "1") return " (a frame failed)";
  if (code == "2") return " (bad input: nothing rendered)";
  if (code == "3") return " (the scene or an input is missing)";
  if (code == "69") return " (Spindle's installation is incomplete)";
  if (code == "75") return " (it asked to be run again)";
  if (code == "78") return " (its resources are too small: it needs more memory; see its log)";
  if (code == "130" || code == "143") return code == "130" ? " (SIGINT)" : " (SIGTERM)";
  return "";
}

/// The scheduler's words for a task that did not end well, or empty.
std::string taskEnding(const TaskState& s) {
  if (s.state.empty() || s.state == "COMPLETED") return "";
  std::string out = s.state;
  const size_t colon = s.exit.find(':');
  const std::string code = colon != std::string::npos ? s.exit.substr(0, colon) : s.exit;
  const std::string signal = colon != std::string::npos ? s.exit.substr(colon + 1) : "0";
  if (signal != "0" && !signal.empty()) out += " by signal " + signal + (signal == "9" ? " (SIGKILL)" : "");
  else if (!code.empty() && code != "0") out += " with exit " + code + (s.note.empty() ? exitMeaning(code) : "");
  if (!s.note.empty()) out += ": " + s.note;
  return out;
}

struct FrameReport {
  int frame = 0;
  FrameVerdict verdict;
  std::vector<std::string> paths;
  std::optional<int> task;  ///< the chunk it belongs to (with --chunk-size)
  // From the last stats record that rendered it (else the last that failed it).
  std::optional<int> attempt;
  std::optional<double> seconds;
  int threads = 0;
  std::string job, host, taskError;
  std::string reason;  ///< the verdict's, with what the task said or the scheduler saw
};

std::string optionalNumber(const std::optional<int>& v) { return v ? std::to_string(*v) : "null"; }

}  // namespace

void printCheckError(const std::string& message, int exitCode) {
  std::printf("{\"frames\": [], \"error\": %s, \"exit_code\": %d}\n", json::string(message).c_str(), exitCode);
  std::fflush(stdout);
}

namespace {
int checkWithArgs(const CheckArgs& args);
}

int runCheck(const CheckArgs& args) {
  try {
    return checkWithArgs(args);
  } catch (const std::exception& e) {
    // A script reading --json learns why no check was made (main prints the ERROR: line).
    if (args.json) printCheckError(e.what(), exitCodeFor(e));
    throw;
  }
}

namespace {

int checkWithArgs(const CheckArgs& args) {
  RenderArgs a = args.render;
  if (a.chunkSize && *a.chunkSize < 1) throw UsageError("--chunk-size must be at least 1 (got " + std::to_string(*a.chunkSize) + ")");
  a.skipExisting.clear();
  // --chunk-size alone numbers the tasks in the report; with --task-index it checks
  // that task's chunk only, as render renders it.
  const std::optional<int> chunkSize = a.chunkSize;
  const int indexBase = a.indexBase.value_or(1);
  if (a.chunkSize && !a.taskIndex) a.chunkSize.reset(), a.indexBase.reset();
  const PreparedRun run = prepareRun(a);
  for (const std::string& w : run.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const SequencePlan& plan = run.plan;

  // Which task renders each frame: its place among the whole run's frames, cut as the
  // tasks cut them (--chunk-size, --index-base).
  std::map<int, int> taskOfFrame;
  if (chunkSize && *chunkSize > 0)
    for (size_t k = 0; k < run.frames.size(); ++k) taskOfFrame.emplace(run.frames[k], indexBase + static_cast<int>(k) / *chunkSize);
  std::vector<std::string> unreadStats;
  const std::vector<StatsFileContents> stats = args.statsDir.empty() ? std::vector<StatsFileContents>{}
                                                                      : readStatsFolder(args.statsDir, unreadStats);
  for (const std::string& u : unreadStats) std::fprintf(stderr, "warning: --stats-dir: left out %s\n", u.c_str());
  const std::map<int, TaskState> states = readTaskStates(args.taskStates);

  // Every stats record of each frame, attempts in order (stable: the files' name order
  // within an attempt), gathered once: a job's files hold each frame at most a few times.
  using Record = std::pair<const StatsFileContents*, const StatsFrame*>;
  std::map<int, std::vector<Record>> recordsOfFrame;
  for (const StatsFileContents& c : stats)
    for (const StatsFrame& sf : c.frames) recordsOfFrame[sf.frame].emplace_back(&c, &sf);
  for (auto& [frame, records] : recordsOfFrame)
    std::stable_sort(records.begin(), records.end(), [](const Record& x, const Record& y) { return x.first->attempt < y.first->attempt; });
  // The runs that ended before any frame (exit 78, say), the latest attempt of each task.
  std::map<int, const StatsFileContents*> earlyEnd;
  for (const StatsFileContents& c : stats)
    if (!c.error.empty() && c.task && (!earlyEnd.count(*c.task) || c.attempt >= earlyEnd[*c.task]->attempt)) earlyEnd[*c.task] = &c;

  std::vector<FrameReport> reports;
  std::map<FrameState, int> counts;
  for (const PlannedFrame& f : plan.frames) {
    FrameReport r;
    r.frame = f.frame;
    r.paths = f.paths;
    r.verdict = verifyFrame(run.scene, f.frame, f.paths, plan.formats);
    counts[r.verdict.state]++;
    if (const auto t = taskOfFrame.find(f.frame); t != taskOfFrame.end()) r.task = t->second;
    // The last rendering wins, else the last failure.
    const StatsFileContents* rendered = nullptr;
    const StatsFrame* renderedFrame = nullptr;
    const StatsFileContents* failed = nullptr;
    const StatsFrame* failedFrame = nullptr;
    if (const auto found = recordsOfFrame.find(f.frame); found != recordsOfFrame.end())
      for (const auto& [c, sf] : found->second) {
        if (sf->status == "rendered") rendered = c, renderedFrame = sf;
        else if (sf->status == "failed") failed = c, failedFrame = sf;
      }
    const StatsFileContents* source = rendered ? rendered : failed;
    if (source) {
      r.attempt = source->attempt;
      r.job = source->job;
      r.host = source->host;
      r.threads = source->threads;
      if (source->task && !r.task) r.task = source->task;
    }
    if (renderedFrame) r.seconds = renderedFrame->seconds;
    r.reason = r.verdict.reason();
    if (r.verdict.state == FrameState::Ok && renderedFrame && !renderedFrame->replaced.empty())
      r.reason = "rendered again by task " + optionalNumber(rendered->task) + " attempt " + std::to_string(rendered->attempt) +
                 ": it was " + renderedFrame->replaced;
    if (r.verdict.state != FrameState::Ok) {
      if (failedFrame && (!rendered || failed->attempt >= rendered->attempt)) {
        r.taskError = failedFrame->error;
        r.reason += "; task " + optionalNumber(failed->task) + " attempt " + std::to_string(failed->attempt) + " said: " + failedFrame->error;
      }
      // A run of its task that ended before any frame (exit 78, say), later than any
      // rendering of it: its words.
      const auto end = r.task ? earlyEnd.find(*r.task) : earlyEnd.end();
      const StatsFileContents* early = end != earlyEnd.end() && (!rendered || end->second->attempt >= rendered->attempt) ? end->second : nullptr;
      if (early && r.taskError.empty())
        r.reason += "; task " + optionalNumber(early->task) + " attempt " + std::to_string(early->attempt) + " said: " + early->error;
      if (r.task)
        if (const auto s = states.find(*r.task); s != states.end() && !taskEnding(s->second).empty())
          r.reason += "; the scheduler: task " + std::to_string(*r.task) + " " + taskEnding(s->second);
    }
    reports.push_back(std::move(r));
  }
  const int total = static_cast<int>(reports.size()), ok = counts[FrameState::Ok];
  const int exitCode = ok == total ? kExitOk : kExitFrameFailed;

  // What the frames measured say the rest will take: CPU-seconds a frame (seconds times
  // the task's threads), over the frames that rendered.
  int measured = 0;
  double cpuSeconds = 0, wallSeconds = 0;
  for (const FrameReport& r : reports)
    if (r.seconds && *r.seconds > 0) ++measured, cpuSeconds += *r.seconds * std::max(1, r.threads), wallSeconds += *r.seconds;
  const double perFrame = measured ? cpuSeconds / measured : 0;
  const double hoursAll = perFrame * total / 3600, hoursLeft = perFrame * (total - ok) / 3600;

  if (args.json) {
    std::string out = "{\"frames\": [";
    for (size_t i = 0; i < reports.size(); ++i) {
      const FrameReport& r = reports[i];
      std::string paths;
      for (const std::string& p : r.paths) paths += (paths.empty() ? "" : ", ") + json::string(p);
      out += std::string(i ? "," : "") + "\n  {\"frame\": " + std::to_string(r.frame) + ", \"status\": " +
             json::string(frameStateName(r.verdict.state)) + ", \"reason\": " + json::string(r.reason) + ", \"paths\": [" + paths +
             "], \"seconds\": " + (r.seconds ? json::number(*r.seconds) : "null") + ", \"task\": " + optionalNumber(r.task) +
             ", \"attempt\": " + optionalNumber(r.attempt) + ", \"job\": " + (r.job.empty() ? "null" : json::string(r.job)) +
             ", \"host\": " + (r.host.empty() ? "null" : json::string(r.host)) + "}";
    }
    out += "\n], \"total\": " + std::to_string(total);
    for (FrameState s : {FrameState::Ok, FrameState::Missing, FrameState::Stale, FrameState::Damaged})
      out += ", \"" + std::string(frameStateName(s)) + "\": " + std::to_string(counts[s]);
    std::string tasks;
    for (const auto& [index, s] : states)
      tasks += (tasks.empty() ? "" : ", ") + ("{\"task\": " + std::to_string(index) + ", \"state\": " + json::string(s.state) +
                                              ", \"exit\": " + json::string(s.exit) + "}");
    out += ", \"tasks\": [" + tasks + "]";
    out += ", \"estimate\": {\"frames_measured\": " + std::to_string(measured) +
           ", \"mean_seconds\": " + json::number(measured ? wallSeconds / measured : 0) +
           ", \"cpu_seconds_per_frame\": " + json::number(perFrame) + ", \"cpu_hours\": " + json::number(hoursAll) +
           ", \"cpu_hours_left\": " + json::number(hoursLeft) + "}";
    out += ", \"exit_code\": " + std::to_string(exitCode) + "}\n";
    std::fputs(out.c_str(), stdout);
  } else {
    std::printf("%-8s %-8s %8s %6s %8s %8s  %s\n", "frame", "status", "seconds", "task", "attempt", "job", "reason");
    for (const FrameReport& r : reports) {
      char seconds[32] = "-";
      if (r.seconds) std::snprintf(seconds, sizeof seconds, "%.3f", *r.seconds);
      std::printf("%-8d %-8s %8s %6s %8s %8s  %s\n", r.frame, frameStateName(r.verdict.state), seconds,
                  r.task ? std::to_string(*r.task).c_str() : "-", r.attempt ? std::to_string(*r.attempt).c_str() : "-",
                  r.job.empty() ? "-" : r.job.c_str(), r.reason.c_str());
    }
    std::printf("%d frames: %d ok, %d missing, %d stale, %d damaged\n", total, ok, counts[FrameState::Missing], counts[FrameState::Stale],
                counts[FrameState::Damaged]);
    // The scheduler's word on the tasks that hold frames not ok.
    std::set<int> tasksNotOk;
    for (const FrameReport& r : reports)
      if (r.verdict.state != FrameState::Ok && r.task) tasksNotOk.insert(*r.task);
    for (const auto& [index, s] : states)
      if (tasksNotOk.count(index) && !taskEnding(s).empty()) std::printf("task %d: %s\n", index, taskEnding(s).c_str());
    if (measured)
      std::printf("measured: %d frames rendered, %.4g s each on average (%.4g CPU-seconds): about %.4g CPU-hours for all %d, %.4g for the %d not ok\n",
                  measured, wallSeconds / measured, perFrame, hoursAll, total, hoursLeft, total - ok);
  }
  std::fflush(stdout);
  return exitCode;
}

}  // namespace

}  // namespace spindle::cli
