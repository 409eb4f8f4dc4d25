// `spindle suite SUITE.yaml`: a regression suite in one process. Every test's frames are
// rendered (start-up paid once), compared with their references by diff's rules, and
// told as text, JSON, JUnit XML, GitHub annotations and one HTML report; --update makes
// the references anew where they fail, warn or are missing.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include "cli/ci_report.h"
#include "cli/commands.h"
#include "cli/diff_report.h"
#include "cli/diff_results.h"
#include "cli/signals.h"
#include "cli/suite_file.h"
#include "spindle/error.h"
#include "spindle/image/image_diff.h"
#include "spindle/image/image_io.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/sequence/output_path.h"
#include "spindle/sequence/sequence.h"
#include "spindle/support/atomic_file.h"
#include "spindle/support/process_limits.h"
#include "spindle/trace/renderer.h"
#include "support/json.h"

namespace spindle::cli {

namespace fs = std::filesystem;

namespace {

/// One test's run: what it rendered, what it compared, what --update did, what to print.
struct TestRun {
  DiffRun diff;
  double renderSeconds = 0;
  std::vector<std::string> warnings;
  std::vector<std::string> updated;  ///< "wrote PATH (why)" / "removed PATH (why)"
  bool updateFailed = false;
};

/// Renders quietly: the suite tells the outcome, not the progress.
class QuietObserver : public SequenceObserver {
 public:
  void frameEnded(const FrameRecord& r) override {
    if (r.status == FrameRecord::Status::Failed && firstError.empty()) firstError = "frame " + std::to_string(r.frame) + ": " + r.error;
  }
  std::string firstError;
};

std::string outputPattern(const SuiteFile& suite, const SuiteTest& t) { return (fs::path(suite.output) / (t.name + "_####.exr")).string(); }

/// Renders test `t`'s frames into the suite's output folder; "" when every frame is on disk, else why not.
std::string renderTest(const SuiteFile& suite, const SuiteTest& t, int threads, TestRun& out) {
  RenderArgs ra;
  ra.scene = t.scene;
  ra.frames = t.frames;
  ra.output = outputPattern(suite, t);
  ra.resolution = t.resolution;
  ra.samples = t.samples;
  ra.integrator = t.integrator;
  ra.variancePass = t.thresholds && t.thresholds->ztest;
  ra.progress = "none";
  const auto start = std::chrono::steady_clock::now();
  try {
    PreparedRun run = prepareRun(ra);
    checkRunAssets(run);
    out.warnings = run.warnings;
    for (ImageFormat f : run.plan.formats) prepareWriter(f, run.scene.render);
    checkFolders(run.plan, true);
    RenderOptions options;
    options.threads = threads;
    checkRenderOptions(options);
    Renderer renderer(run.scene, options);
    QuietObserver observer;
    const SequenceResult result = runSequence(run.plan, run.scene, renderer, observer, signalRequests(false));
    out.renderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (result.exitCode != kExitOk) return !observer.firstError.empty() ? observer.firstError : result.why;
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

/// Copies `from` over `to`, whole or not at all.
void copyWhole(const std::string& from, const std::string& to) {
  writeAtomically(to, [&](const std::string& tmp) { fs::copy_file(from, tmp, fs::copy_options::overwrite_existing); });
}

void runTest(const SuiteFile& suite, size_t index, const std::string& reportDir, bool thumbnails, bool update, int threads, TestRun& out) {
  const SuiteTest& t = suite.tests[index];
  DiffRun& run = out.diff;
  run.name = t.name;
  run.a = t.reference;
  run.b = outputPattern(suite, t);
  run.frames = t.frames;
  run.source = t.scene;
  try {
    run.options = t.thresholds ? diffOptions(*t.thresholds, true, "thresholds.") : diffOptions(Thresholds{}, false);
  } catch (const std::exception& e) {
    run.error = e.what();
    return;
  }
  run.error = renderTest(suite, t, threads, out);
  if (!run.error.empty()) return;
  // Each frame against its reference; then the references no frame of the test has.
  const std::vector<int> frames = parseFrameSpec(t.frames);
  std::vector<int> referenced;
  try {
    referenced = framesOnDisk(t.reference);  // (none when the folder is not there yet)
  } catch (const std::exception& e) {
    run.error = std::string("reference: ") + e.what();
    return;
  }
  DiffOptions o = run.options;
  for (int f : frames) {
    const std::string ref = expandOutputPattern(t.reference, f), frame = expandOutputPattern(run.b, f);
    if (!std::binary_search(referenced.begin(), referenced.end(), f)) {
      run.entries.push_back(missingEntry(f, ref, frame, true));
      continue;
    }
    DiffEntry e;
    e.frame = f;
    e.a = ref;
    e.b = frame;
    if (!reportDir.empty()) {
      e.images = "images/t" + std::to_string(index) + "_f" + std::to_string(f) + "_";
      e.thumbnails = thumbnails;
      o.reportImages = (fs::path(reportDir) / e.images).string();
      o.reportThumbnail = thumbnails ? kReportThumbnail : 0;
    }
    e.report = diffImages(e.a, e.b, o);
    run.entries.push_back(std::move(e));
  }
  for (int f : referenced)
    if (std::find(frames.begin(), frames.end(), f) == frames.end()) {
      const std::string ref = expandOutputPattern(t.reference, f);
      run.entries.push_back(missingEntry(f, ref, expandOutputPattern(run.b, f), false,
                                         "no frame: the test renders no frame " + std::to_string(f) + " (frames: " + t.frames +
                                             ") for the reference '" + ref + "' (--update removes it)"));
    }
  std::sort(run.entries.begin(), run.entries.end(), [](const DiffEntry& x, const DiffEntry& y) { return x.frame < y.frame; });
  if (!update) return;
  for (const DiffEntry& e : run.entries) {
    if (e.report.verdict == DiffVerdict::Pass) continue;
    const std::string why = std::string(verdictName(e.report.verdict)) + ": " + (e.report.message.empty() ? reasonText(e.report.reason) : e.report.message);
    try {
      if (e.report.reason.criterion == "no frame") {
        fs::remove(e.a);
        out.updated.push_back("removed " + e.a + " (no frame of the test: " + t.frames + ")");
      } else {
        fs::create_directories(fs::path(e.a).parent_path());
        copyWhole(e.b, e.a);
        out.updated.push_back("wrote " + e.a + " (" + why + ")");
      }
    } catch (const std::exception& ex) {
      out.updated.push_back("ERROR: could not update " + e.a + ": " + ex.what());
      out.updateFailed = true;
    }
  }
}

std::string testJson(const TestRun& t) {
  const DiffRun& r = t.diff;
  std::string s = "{\"name\": " + json::string(r.name) + ", \"scene\": " + json::string(r.source) + ", \"reference\": " + json::string(r.a) +
                  ", \"output\": " + json::string(r.b) + ", \"frames_spec\": " + json::string(r.frames) +
                  ", \"thresholds\": " + thresholdsJson(r.options) + ", \"render_seconds\": " + json::number(t.renderSeconds) +
                  ", \"summary\": " + summaryJson(r) + ", \"updated\": [";
  for (size_t i = 0; i < t.updated.size(); ++i) s += (i ? ", " : "") + json::string(t.updated[i]);
  s += "], \"frames\": [";
  for (size_t i = 0; i < r.entries.size(); ++i) s += std::string(i ? ",\n    " : "\n    ") + entryJson(r.entries[i]);
  return s + "]}";
}

void printTest(const TestRun& t) {
  const DiffRun& r = t.diff;
  const DiffVerdict worst = static_cast<DiffVerdict>(r.worst());
  std::printf("test %s (%s): %s", r.name.c_str(), r.source.c_str(), verdictName(worst));
  if (!r.error.empty()) std::printf("\n  ERROR: %s\n", r.error.c_str());
  else std::printf(", %zu frames, rendered in %.2f s\n", r.entries.size(), t.renderSeconds);
  for (const std::string& w : t.warnings) std::printf("  warning: %s\n", w.c_str());
  for (const DiffEntry& e : r.entries) {
    std::string why = reasonText(e.report.reason);
    if (e.report.verdict == DiffVerdict::Mismatch || e.report.verdict == DiffVerdict::Unreadable || why == "no reference" || why == "no frame")
      why = e.report.message;
    std::printf("  frame %d: %s%s\n", e.frame, verdictName(e.report.verdict), why.empty() ? "" : (": " + why).c_str());
  }
  for (const std::string& u : t.updated) std::printf("  %s\n", u.c_str());
  std::fflush(stdout);
}

}  // namespace

int runSuite(const SuiteArgs& a) {
  if (a.jobs < 1 || a.jobs > 64) throw UsageError("--jobs must be in [1, 64] (got " + std::to_string(a.jobs) + ")");
  if (!a.annotations.empty() && a.annotations != "github") throw UsageError("--annotations: expected 'github', got '" + a.annotations + "'");
  installSignalHandlers();
  const SuiteFile suite = readSuiteFile(a.suite, a.output);
  bool outputFailed = false;
  std::string reportProblem;
  if (!a.report.empty()) reportProblem = prepareReportFolder(a.report);
  const std::string reportDir = !a.report.empty() && reportProblem.empty() ? a.report : "";
  if (!reportProblem.empty()) printError("--report: " + reportProblem + " (the suite goes on without it)"), outputFailed = true;
  size_t frameCount = 0;
  for (const SuiteTest& t : suite.tests) frameCount += parseFrameSpec(t.frames).size();
  const bool thumbnails = frameCount > kReportFullSizeFrames;

  // Up to --jobs tests at once, each with its share of the CPUs; told in the suite's order.
  std::vector<TestRun> runs(suite.tests.size());
  const int jobs = std::min<int>(a.jobs, static_cast<int>(suite.tests.size()));
  const int threads = jobs > 1 ? std::max(1, availableCpus() / jobs) : 0;
  std::atomic<size_t> next{0};
  std::mutex printing;
  std::vector<bool> done(runs.size(), false);
  size_t printed = 0;
  auto worker = [&] {
    for (size_t i; (i = next++) < runs.size();) {
      if (!stopRequested()) runTest(suite, i, reportDir, thumbnails, a.update, threads, runs[i]);
      else runs[i].diff.error = "not run: the suite was stopped", runs[i].diff.name = suite.tests[i].name;
      std::lock_guard<std::mutex> lock(printing);
      done[i] = true;
      for (; printed < runs.size() && done[printed]; ++printed)
        if (!a.json) printTest(runs[printed]);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();

  std::vector<const DiffRun*> diffRuns;
  int worst = 0, errors = 0, frames = 0;
  int counts[5] = {};
  bool updateFailed = false;
  for (const TestRun& t : runs) {
    diffRuns.push_back(&t.diff);
    worst = std::max(worst, t.diff.worst());
    errors += !t.diff.error.empty();
    frames += static_cast<int>(t.diff.entries.size());
    for (const DiffEntry& e : t.diff.entries) ++counts[static_cast<int>(e.report.verdict)];
    updateFailed |= t.updateFailed;
  }
  const int exitCode = a.update ? (updateFailed || errors ? static_cast<int>(DiffVerdict::Unreadable) : 0) : worst;
  const std::string verdict = a.update ? (exitCode == 0 ? "UPDATED" : "UNREADABLE") : verdictName(static_cast<DiffVerdict>(worst));
  const std::string summary = "{\"tests\": " + std::to_string(runs.size()) + ", \"frames\": " + std::to_string(frames) +
                              ", \"pass\": " + std::to_string(counts[0]) + ", \"warn\": " + std::to_string(counts[1]) +
                              ", \"fail\": " + std::to_string(counts[2]) + ", \"mismatch\": " + std::to_string(counts[3]) +
                              ", \"unreadable\": " + std::to_string(counts[4]) + ", \"errors\": " + std::to_string(errors) +
                              ", \"update\": " + (a.update ? "true" : "false") + ", \"verdict\": " + json::string(verdict) +
                              ", \"exit_code\": " + std::to_string(exitCode) + "}";
  std::string document = "{\"suite\": " + json::string(suite.path) + ", \"summary\": " + summary + ",\n \"tests\": [";
  for (size_t i = 0; i < runs.size(); ++i) document += std::string(i ? ",\n  " : "\n  ") + testJson(runs[i]);
  document += "\n]}";
  if (a.json) std::printf("%s\n", document.c_str());
  else
    std::printf("%zu tests, %d frames: %d pass, %d warn, %d fail, %d mismatch, %d unreadable; %d tests could not render\n%s\n", runs.size(),
                frames, counts[0], counts[1], counts[2], counts[3], counts[4], errors, verdict.c_str());
  std::fflush(stdout);
  for (const TestRun& t : runs)
    if (!t.diff.error.empty()) printError("test " + t.diff.name + ": " + t.diff.error);
  if (!a.annotations.empty()) printAnnotations(a.json ? stderr : stdout, diffRuns);
  if (!reportDir.empty()) {
    try {
      writeDiffReport(reportDir, diffRuns, "Spindle suite " + fs::path(suite.path).filename().string(), document);
      if (!a.json) std::printf("report: %s\n", (fs::path(reportDir) / "index.html").c_str());
    } catch (const std::exception& e) {
      printError(std::string("--report: ") + e.what()), outputFailed = true;
    }
  }
  if (!a.junit.empty()) {
    try {
      writeJUnit(a.junit, fs::path(suite.path).filename().string(), diffRuns);
    } catch (const std::exception& e) {
      printError(std::string("--junit: ") + e.what()), outputFailed = true;
    }
  }
  if (stopRequested()) return stopExitCode();
  return outputFailed ? static_cast<int>(DiffVerdict::Unreadable) : exitCode;
}

int runSuiteCommand(const SuiteArgs& a) {
  return withComparisonExitCodes(a.json, [&] { return runSuite(a); });
}

}  // namespace spindle::cli
