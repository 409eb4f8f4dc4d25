#include "scene/typed_yaml.h"

#include <algorithm>

namespace spindle {

size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

int YamlReader::lookup(const YamlNode& n, const std::string& what, const std::vector<std::string>& names) const {
  const std::string name = string(n, what);
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string msg = what + ": no such name '" + name + "'";
  if (names.empty()) msg += " (none are defined)";
  else {
    msg += "; defined:";
    for (const auto& k : names) msg += " " + k;
  }
  fail(n, msg);
}

}  // namespace spindle
