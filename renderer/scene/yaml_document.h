#pragma once
// A YAML document as a plain tree with 1-based positions. The only place yaml-cpp
// is used: the tree is built from parser events, so aliases and anchors are refused
// before anything expands, and depth and size are capped.
#include <memory>
#include <string>
#include <vector>

#include "spindle/error.h"

namespace spindle {

struct YamlNode {
  enum class Kind { Null, Scalar, Sequence, Map };
  Kind kind = Kind::Null;
  int line = 0, col = 0;  // 1-based
  std::string text;       // scalars
  bool quoted = false;    // a quoted scalar is always a string
  // A map's empty value whose key's line goes on with a '#': YAML read the rest of the
  // line as a comment (`output: ####.png`); the comment, for the error's hint.
  std::string comment;
  std::vector<std::unique_ptr<YamlNode>> items;  // sequence items, or map values
  std::vector<std::unique_ptr<YamlNode>> keys;   // map keys, parallel to items

  bool isMap() const { return kind == Kind::Map; }
  bool isSequence() const { return kind == Kind::Sequence; }
  bool isScalar() const { return kind == Kind::Scalar; }
};

/// A scene file's limits (scenes/README.md, "Limits"): room for 250,000 animated objects
/// in the verbose form (about 30 nodes and 240 bytes each; 100,000 load in 8 s and 0.6 GB),
/// while a file of nothing but nodes stops near 1.6 GB of memory.
struct YamlLimits {
  size_t maxBytes = 256u << 20;
  int maxDepth = 32;
  size_t maxNodes = 8'000'000;
};

/// Parses one YAML document; an empty document is a Null root. Throws SceneError.
std::unique_ptr<YamlNode> parseYaml(const std::string& text, const std::string& fileName,
                                    const YamlLimits& limits = {});

}  // namespace spindle
