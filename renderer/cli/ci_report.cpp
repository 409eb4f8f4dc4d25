#include "cli/ci_report.h"

#include <cmath>

#include "cli/markup.h"
#include "spindle/support/atomic_file.h"

namespace spindle::cli {

namespace {

std::string xml(const std::string& s) { return escapeMarkup(s); }

std::string caseName(const DiffEntry& e) { return e.frame == kNoFrame ? e.b : "frame " + std::to_string(e.frame); }

/// Why, in one line: the reason and the message (which may start with it already).
std::string why(const DiffEntry& e) {
  const std::string reason = reasonText(e.report.reason), &message = e.report.message;
  if (message.empty()) return reason;
  if (reason.empty() || message.compare(0, reason.size(), reason) == 0) return message;
  return reason + ": " + message;
}

/// GitHub's workflow commands: '%', CR and LF escaped in the message; also ',' and ':'
/// in properties.
std::string escapeData(const std::string& s, bool property) {
  std::string out;
  for (char c : s) {
    if (c == '%') out += "%25";
    else if (c == '\r') out += "%0D";
    else if (c == '\n') out += "%0A";
    else if (property && c == ':') out += "%3A";
    else if (property && c == ',') out += "%2C";
    else out += c;
  }
  return out;
}

}  // namespace

void writeJUnit(const std::string& path, const std::string& title, const std::vector<const DiffRun*>& runs) {
  int tests = 0, failures = 0, errors = 0;
  std::string body;
  for (const DiffRun* run : runs) {
    const std::string name = run->name.empty() ? run->b : run->name;
    int t = 0, f = 0, e = 0;
    std::string cases;
    if (!run->error.empty()) {
      ++t, ++e;
      cases += "    <testcase name=\"render\" classname=\"" + xml(name) + "\"><error message=\"" + xml(run->error) + "\">" + xml(run->error) +
               "</error></testcase>\n";
    }
    for (const DiffEntry& entry : run->entries) {
      ++t;
      const DiffVerdict v = entry.report.verdict;
      cases += "    <testcase name=\"" + xml(caseName(entry)) + "\" classname=\"" + xml(name) + "\" file=\"" + xml(entry.b) + "\">";
      if (v == DiffVerdict::Fail) {
        ++f;
        cases += "<failure message=\"" + xml(why(entry)) + "\" type=\"" + xml(entry.report.reason.criterion) + "\">" + xml(entry.a) +
                 " against " + xml(entry.b) + ": " + xml(why(entry)) + "</failure>";
      } else if (v == DiffVerdict::Mismatch || v == DiffVerdict::Unreadable) {
        ++e;
        cases += "<error message=\"" + xml(why(entry)) + "\" type=\"" + verdictName(v) + "\">" + xml(why(entry)) + "</error>";
      } else if (v == DiffVerdict::Warn) {
        cases += "<system-out>WARNING: " + xml(why(entry)) + "</system-out>";
      }
      cases += "</testcase>\n";
    }
    tests += t, failures += f, errors += e;
    body += "  <testsuite name=\"" + xml(name) + "\" tests=\"" + std::to_string(t) + "\" failures=\"" + std::to_string(f) + "\" errors=\"" +
            std::to_string(e) + "\" skipped=\"0\">\n" + cases + "  </testsuite>\n";
  }
  const std::string doc = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"" + xml(title) + "\" tests=\"" + std::to_string(tests) +
                          "\" failures=\"" + std::to_string(failures) + "\" errors=\"" + std::to_string(errors) + "\">\n" + body + "</testsuites>\n";
  writeTextAtomically(path, doc);
}

void printAnnotations(std::FILE* out, const std::vector<const DiffRun*>& runs) {
  for (const DiffRun* run : runs) {
    const std::string title = "spindle " + std::string(run->name.empty() ? "diff" : "suite: " + run->name);
    // A suite's test points at its scene (in the repository; its frames are not).
    if (!run->error.empty())
      std::fprintf(out, "::error file=%s,title=%s::%s\n", escapeData(run->source.empty() ? run->name : run->source, true).c_str(),
                   escapeData(title, true).c_str(), escapeData(run->error, false).c_str());
    for (const DiffEntry& e : run->entries) {
      const DiffVerdict v = e.report.verdict;
      if (v == DiffVerdict::Pass) continue;
      const std::string message = (e.frame == kNoFrame ? std::string() : "frame " + std::to_string(e.frame) + ": ") + verdictName(v) + ": " + why(e);
      std::fprintf(out, "::%s file=%s,title=%s::%s\n", v == DiffVerdict::Warn ? "warning" : "error",
                   escapeData(run->source.empty() ? e.b : run->source, true).c_str(),
                   escapeData(title, true).c_str(), escapeData(message, false).c_str());
    }
  }
  std::fflush(out);
}

}  // namespace spindle::cli
