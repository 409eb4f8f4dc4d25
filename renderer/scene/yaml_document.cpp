#include "scene/yaml_document.h"

#include <algorithm>
#include <optional>
#include <string_view>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

namespace spindle {

namespace {

class TreeBuilder : public YAML::EventHandler {
 public:
  TreeBuilder(const std::string& file, const std::string& text, const YamlLimits& limits) : file_(file), text_(text), limits_(limits) {}

  std::unique_ptr<YamlNode> root;
  std::optional<SceneError> keyError;  // the first key that is not a plain name

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    checkAnchor(mark, anchor);
    attach(make(YamlNode::Kind::Null, mark));
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    fail(mark, "aliases (*name) are not supported in scene files; write the value out");
  }
  void OnAnchor(const YAML::Mark& mark, const std::string&) override {
    fail(mark, "anchors (&name) are not supported in scene files; write the value out");
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    checkAnchor(mark, anchor);
    checkTag(mark, tag);
    auto node = make(YamlNode::Kind::Scalar, mark);
    node->text = value;
    node->quoted = tag == "!";
    attach(std::move(node));
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(YamlNode::Kind::Sequence, mark, tag, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(YamlNode::Kind::Map, mark, tag, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& what) {
    fail(mark.line + 1, mark.column + 1, what);
  }
  [[noreturn]] void fail(int line, int col, const std::string& what) {
    throw SceneError({file_, line, col}, what);
  }
  void checkAnchor(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) fail(mark, "anchors (&name) are not supported in scene files; write the value out");
  }
  void checkTag(const YAML::Mark& mark, const std::string& tag) {
    if (tag.empty() || tag == "?" || tag == "!") return;
    fail(mark, "YAML tags ('" + tag + "') are not supported in scene files");
  }
  std::unique_ptr<YamlNode> make(YamlNode::Kind kind, const YAML::Mark& mark) {
    if (++nodes_ > limits_.maxNodes)
      fail(mark, "scene file too large: more than " + std::to_string(limits_.maxNodes) +
                     " YAML nodes, the limit of a scene file (about 250,000 animated objects written out in full)");
    auto node = std::make_unique<YamlNode>();
    node->kind = kind;
    node->line = mark.line + 1;
    node->col = mark.column + 1;
    return node;
  }
  void open(YamlNode::Kind kind, const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor) {
    checkAnchor(mark, anchor);
    checkTag(mark, tag);
    if (static_cast<int>(stack_.size()) >= limits_.maxDepth)
      fail(mark, "nesting deeper than " + std::to_string(limits_.maxDepth) + " levels");
    auto node = make(kind, mark);
    YamlNode* raw = node.get();
    attach(std::move(node));
    stack_.push_back({raw, nullptr});
  }
  void close() { stack_.pop_back(); }
  void attach(std::unique_ptr<YamlNode> node) {
    if (stack_.empty()) {
      if (root) fail(node->line, node->col, "more than one YAML document in the file (one scene or one set of rules a file)");
      root = std::move(node);
      return;
    }
    YamlNode* parent = stack_.back().node;
    if (parent->kind == YamlNode::Kind::Sequence) {
      parent->items.push_back(std::move(node));
      return;
    }
    // In a map, events alternate key, value.
    std::unique_ptr<YamlNode>& pending = stack_.back().pendingKey;
    if (!pending) {
      // Told only once the document has parsed: yaml-cpp reads an unclosed '[' or '{'
      // as a key first, and its syntax error then says what is really wrong.
      if (node->kind != YamlNode::Kind::Scalar && !keyError)
        keyError = SceneError({file_, node->line, node->col}, "map keys must be plain names");
      for (const auto& k : parent->keys)
        if (k->text == node->text)
          fail(node->line, node->col, "duplicate key '" + node->text + "' (first at line " +
                                          std::to_string(k->line) + ")");
      pending = std::move(node);
    } else {
      if (node->kind == YamlNode::Kind::Null) placeEmptyValue(*pending, *node);
      parent->keys.push_back(std::move(pending));
      parent->items.push_back(std::move(node));
    }
  }
  /// yaml-cpp places an empty value where the next token starts (often the next line):
  /// put it on its key's line, after the ':', and keep a comment that follows there.
  void placeEmptyValue(const YamlNode& key, YamlNode& value) const {
    const std::string_view line = lineText(key.line);
    const size_t from = static_cast<size_t>(key.col - 1) + key.text.size();
    const size_t colon = line.find(':', std::min(from, line.size()));
    if (colon == std::string_view::npos) return;
    const size_t at = line.find_first_not_of(" \t", colon + 1);
    value.line = key.line;
    value.col = static_cast<int>((at == std::string_view::npos ? colon + 1 : at) + 1);
    if (at != std::string_view::npos && line[at] == '#') value.comment = std::string(line.substr(at));
  }

 public:
  /// Line `n` (1-based) of the document, without its end of line.
  std::string_view lineText(int n) const {
    size_t start = 0;
    for (int k = 1; k < n && start != std::string::npos; ++k) {
      start = text_.find('\n', start);
      if (start != std::string::npos) ++start;
    }
    if (start == std::string::npos || start > text_.size()) return {};
    size_t end = text_.find('\n', start);
    if (end == std::string::npos) end = text_.size();
    if (end > start && text_[end - 1] == '\r') --end;
    return std::string_view(text_).substr(start, end - start);
  }

 private:

  std::string file_;
  const std::string& text_;
  YamlLimits limits_;
  size_t nodes_ = 0;
  struct Open {
    YamlNode* node;
    std::unique_ptr<YamlNode> pendingKey;  // a map's key waiting for its value
  };
  std::vector<Open> stack_;
};

}  // namespace

std::unique_ptr<YamlNode> parseYaml(const std::string& text, const std::string& fileName,
                                    const YamlLimits& limits) {
  if (text.size() > limits.maxBytes)
    throw SceneError({fileName, 0, 0}, "scene file too large (" + std::to_string(text.size()) + " bytes; a scene file's limit is " +
                                           std::to_string(limits.maxBytes) + " bytes, 256 MiB)");
  if (text.find('\0') != std::string::npos) throw SceneError({fileName, 0, 0}, "scene file contains NUL bytes");
  std::istringstream in(text);
  TreeBuilder builder(fileName, text, limits);
  try {
    YAML::Parser parser(in);
    // A second document is reported by attach(), which sees a root already there.
    while (parser.HandleNextDocument(builder)) {
    }
  } catch (const YAML::Exception& e) {
    // A key without its ':' (`material clay`) is a plain scalar that runs on into the
    // next line, where yaml-cpp finds the ':' it cannot place: name the line that lacks it.
    // YAML indents with spaces only; a tab there reads as content, and the error is elsewhere.
    for (int n = e.mark.line + 1; n >= std::max(1, e.mark.line); --n) {
      const std::string_view line = builder.lineText(n);
      const size_t indent = line.find_first_not_of(' ');
      if (indent != std::string_view::npos && line[indent] == '\t')
        throw SceneError({fileName, n, static_cast<int>(indent) + 1},
                         "YAML syntax error: a tab in the indentation (YAML indents with spaces only)");
    }
    if (e.msg == "illegal map value")
      for (int n = e.mark.line; n >= 1; --n) {
        const std::string_view line = builder.lineText(n);
        const size_t first = line.find_first_not_of(" \t-");
        if (first == std::string_view::npos || line[first] == '#') continue;
        if (line.find(':') != std::string_view::npos) break;
        const std::string_view written = line.substr(first, line.find_last_not_of(" \t") + 1 - first);
        throw SceneError({fileName, n, static_cast<int>(first) + 1},
                         "YAML syntax error: '" + std::string(written) + "' has no ':' after its key (write 'key: value')");
      }
    throw SceneError({fileName, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
  }
  if (builder.keyError) throw *builder.keyError;
  if (!builder.root) {
    auto empty = std::make_unique<YamlNode>();
    empty->line = 1;
    empty->col = 1;
    return empty;
  }
  return std::move(builder.root);
}

}  // namespace spindle
