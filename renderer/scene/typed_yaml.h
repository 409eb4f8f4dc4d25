#pragma once
// The typed-YAML layer under the scene schema: a YamlNode read as a number in a range,
// an integer, a boolean, a name, a vector, a colour, one of a set of words, a reference
// to a defined name, a map with known keys (suggesting the nearest for a typo). Every
// error is a SceneError at the node's file:line:col, with `what` (the scene path of the
// value, "object 'torus' rotation key 2") in front of the message.
#include <cctype>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "scene/yaml_document.h"
#include "spindle/scene/rotation.h"
#include "spindle/error.h"

namespace spindle {

using Keys = std::initializer_list<std::string_view>;

/// How far apart two words are (insertions, deletions, substitutions): for "did you mean".
size_t editDistance(std::string_view a, std::string_view b);

class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  SourceLoc loc(const YamlNode& n) const { return {file_, n.line, n.col}; }
  [[noreturn]] void fail(const YamlNode& n, const std::string& what) const { throw SceneError(loc(n), what); }

  static std::string kindName(const YamlNode& n) {
    switch (n.kind) {
      case YamlNode::Kind::Null:
        return n.comment.empty() ? "nothing"
                                 : "nothing: YAML read '" + n.comment + "' as a comment ('#' starts one); quote a value with a '#' in it, \"" +
                                       n.comment + "\"";
      case YamlNode::Kind::Scalar: return n.quoted ? "the quoted string \"" + n.text + "\" (a number or true/false is written without quotes)" : "'" + n.text + "'";
      case YamlNode::Kind::Sequence: return "a list";
      case YamlNode::Kind::Map: return "a map";
    }
    return "?";
  }

  /// Checks that `n` is a map whose keys are all in `allowed`.
  const YamlNode& map(const YamlNode& n, const std::string& what, Keys allowed) const { return knownKeys(n, what, allowed); }
  const YamlNode& map(const YamlNode& n, const std::string& what, const std::vector<std::string>& allowed) const {
    return knownKeys(n, what, allowed);
  }

  static const YamlNode* find(const YamlNode& m, std::string_view key) {
    for (size_t i = 0; i < m.keys.size(); ++i)
      if (m.keys[i]->text == key) return m.items[i].get();
    return nullptr;
  }
  const YamlNode& required(const YamlNode& m, std::string_view key, const std::string& what) const {
    if (const YamlNode* n = find(m, key)) return *n;
    fail(m, what + ": missing required key '" + std::string(key) + "'");
  }

  double number(const YamlNode& n, const std::string& what) const {
    if (!n.isScalar() || n.quoted) fail(n, what + ": expected a number, got " + kindName(n));
    const std::string& s = n.text;
    double value = 0;
    const char* begin = s.data();
    const char* end = s.data() + s.size();
    if (begin != end && *begin == '+') ++begin;
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec == std::errc::result_out_of_range) fail(n, what + ": number out of range: " + s);
    if (ec != std::errc() || ptr != end || s.empty()) {
      // YAML's own spellings of NaN and infinity (.nan, .inf, -.Inf...) are numbers to a
      // YAML reader, and not to a scene: said as such.
      std::string lower;
      for (char c : std::string_view(begin, static_cast<size_t>(end - begin))) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (lower == ".nan" || lower == ".inf" || lower == "-.inf")
        fail(n, what + ": must be a finite number, got " + s + " (YAML's " + (lower == ".nan" ? "NaN" : "infinity") + ")");
      fail(n, what + ": expected a number, got " + kindName(n));
    }
    if (!std::isfinite(value)) fail(n, what + ": must be a finite number, got " + s);
    return value;
  }
  double number(const YamlNode& n, const std::string& what, double lo, double hi, bool loOpen = false) const {
    const double v = number(n, what);
    if (v < lo || v > hi || (loOpen && v == lo)) {
      std::ostringstream msg;
      msg << what << ": " << n.text << " is out of range " << (loOpen ? "(" : "[") << lo << ", " << hi << "]";
      fail(n, msg.str());
    }
    return v;
  }
  long long integer(const YamlNode& n, const std::string& what, long long lo, long long hi) const {
    if (!n.isScalar() || n.quoted) fail(n, what + ": expected an integer, got " + kindName(n));
    long long value = 0;
    const char* begin = n.text.data();
    const char* end = begin + n.text.size();
    if (begin != end && *begin == '+') ++begin;
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec != std::errc() || ptr != end || n.text.empty())
      fail(n, what + ": expected an integer, got " + kindName(n));
    if (value < lo || value > hi)
      fail(n, what + ": " + n.text + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return value;
  }
  bool boolean(const YamlNode& n, const std::string& what) const {
    if (n.isScalar() && !n.quoted) {
      if (n.text == "true") return true;
      if (n.text == "false") return false;
    }
    fail(n, what + ": expected true or false, got " + kindName(n));
  }
  std::string string(const YamlNode& n, const std::string& what) const {
    if (!n.isScalar() || n.text.empty()) fail(n, what + ": expected a name, got " + kindName(n));
    return n.text;
  }
  template <int N>
  glm::vec<N, double> vec(const YamlNode& n, const std::string& what) const {
    if (!n.isSequence() || n.items.size() != N)
      fail(n, what + ": expected a list of " + std::to_string(N) + " numbers, got " +
                  (n.isSequence() ? "a list of " + std::to_string(n.items.size()) : kindName(n)));
    glm::vec<N, double> v;
    for (int i = 0; i < N; ++i) v[i] = number(*n.items[i], what);
    return v;
  }
  glm::dvec3 nonZero(const YamlNode& n, const std::string& what) const {
    const glm::dvec3 v = vec<3>(n, what);
    if (!(safeLength(v) >= 1e-12)) fail(n, what + ": must not be the zero vector");  // (no square overflows)
    return v;
  }
  glm::dvec3 color(const YamlNode& n, const std::string& what) const {
    const glm::dvec3 c = vec<3>(n, what);
    for (int i = 0; i < 3; ++i)
      if (c[i] < 0) fail(n, what + ": colour components must be >= 0");
    return c;
  }
  template <class Enum>
  Enum choice(const YamlNode& n, const std::string& what, std::initializer_list<std::pair<std::string_view, Enum>> options) const {
    return choice<Enum>(n, what, std::vector<std::pair<std::string_view, Enum>>(options));
  }
  template <class Enum>
  Enum choice(const YamlNode& n, const std::string& what, const std::vector<std::pair<std::string_view, Enum>>& options) const {
    if (n.isScalar())
      for (const auto& [name, value] : options)
        if (n.text == name) return value;
    std::string msg = what + ": expected one of";
    for (const auto& o : options) msg += " " + std::string(o.first);
    fail(n, msg + ", got " + kindName(n));
  }

  /// The index of the name `n` holds in `names` (materials, shapes), or an error that
  /// lists the names defined.
  int lookup(const YamlNode& n, const std::string& what, const std::vector<std::string>& names) const;

 protected:
  template <class Names>
  const YamlNode& knownKeys(const YamlNode& n, const std::string& what, const Names& allowed) const {
    if (!n.isMap()) fail(n, what + ": expected a map, got " + kindName(n));
    for (const auto& key : n.keys) {
      bool known = false;
      for (const auto& a : allowed) known |= key->text == a;
      if (known) continue;
      std::string msg = "unknown key '" + key->text + "' in " + what;
      std::string best;
      size_t bestDistance = 3;
      for (const auto& a : allowed) {
        const size_t d = editDistance(key->text, a);
        if (d < bestDistance) bestDistance = d, best = std::string(a);
      }
      // `shape diamond` as a key: a ':' left out (in a flow map, or on a map's last line).
      const size_t space = key->text.find(' ');
      bool spaced = false;
      for (const auto& a : allowed) spaced |= space != std::string::npos && key->text.substr(0, space) == a;
      if (spaced) msg += " (a ':' missing after '" + key->text.substr(0, space) + "'?)";
      else if (!best.empty()) msg += " (did you mean '" + best + "'?)";
      msg += "; expected one of:";
      for (const auto& a : allowed) msg += " " + std::string(a);
      fail(*key, msg);
    }
    return n;
  }

  std::string file_;
};

}  // namespace spindle
