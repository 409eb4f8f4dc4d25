// The passes table (spindle/scene/passes.h) against what reads it: the loader takes
// every key and nothing else, and scenes/README.md's table of passes says what the code's
// does, row for row.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "spindle/error.h"
#include "spindle/scene/passes.h"
#include "spindle/scene/scene_loader.h"

using namespace spindle;

namespace {

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::stringstream in(row);
  std::string cell;
  std::getline(in, cell, '|');  // before the first bar
  while (std::getline(in, cell, '|')) {
    const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  if (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

std::string unquoted(std::string s) {
  std::string out;
  for (char c : s)
    if (c != '`') out += c;
  return out;
}

}  // namespace

TEST(Passes, TheTableIsConsistent) {
  int offset = 0;
  for (size_t k = 0; k < kPasses.size(); ++k) {
    const PassInfo& info = kPasses[k];
    EXPECT_EQ(static_cast<size_t>(info.pass), k) << info.key << ": rows in the enum's order";
    EXPECT_GE(info.components, 1);
    EXPECT_LE(info.components, 4);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(info.channels[static_cast<size_t>(c)].empty(), c >= info.components) << info.key;
    EXPECT_EQ(passByKey(info.key), info.pass);
    offset += info.components;
  }
  EXPECT_EQ(offset, 18) << "a pass was added: check the docs and the film's producer";
}

TEST(Passes, TheLoaderTakesEveryKeyAndNoOther) {
  std::string all = "[";
  for (const PassInfo& info : kPasses) all += std::string(all.size() > 1 ? ", " : "") + std::string(info.key);
  const std::string scene = "camera: {position: [0, -5, 1], look_at: [0, 0, 0]}\nrender: {passes: " + all + "]}\n";
  const SceneDesc s = loadSceneFromString(scene, "passes.yaml");
  for (const PassInfo& info : kPasses) EXPECT_TRUE(s.render.passes.has(info.pass)) << info.key;
  try {
    loadSceneFromString("camera: {position: [0, -5, 1], look_at: [0, 0, 0]}\nrender: {passes: [depht]}\n", "typo.yaml");
    FAIL() << "an unknown pass loaded";
  } catch (const SceneError& e) {
    const std::string message = e.what();
    for (const PassInfo& info : kPasses) EXPECT_NE(message.find(std::string(info.key)), std::string::npos) << message;
  }
}

TEST(Passes, TheSceneFormatReferenceListsTheTable) {
  std::ifstream in(std::string(SPINDLE_SOURCE_DIR) + "/scenes/README.md");
  ASSERT_TRUE(in) << "scenes/README.md";
  std::vector<std::vector<std::string>> rows;
  bool inSection = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) inSection = line == "## Passes";
    if (inSection && line.rfind("| `", 0) == 0) rows.push_back(cells(line));
  }
  ASSERT_EQ(rows.size(), kPasses.size()) << "one row per pass under '## Passes'";
  for (size_t k = 0; k < kPasses.size(); ++k) {
    const PassInfo& info = kPasses[k];
    ASSERT_EQ(rows[k].size(), 5u) << info.key;
    EXPECT_EQ(unquoted(rows[k][0]), info.key);
    std::string channels;
    for (int c = 0; c < info.components; ++c) channels += (c ? " " : "") + std::string(info.channels[static_cast<size_t>(c)]);
    EXPECT_EQ(unquoted(rows[k][1]), channels) << info.key;
    EXPECT_EQ(rows[k][2], info.pixelType == PassPixelType::Float ? "float" : "colour") << info.key;
    EXPECT_EQ(rows[k][3], info.rule == PassRule::Mean ? "mean" : info.rule == PassRule::Nearest ? "nearest" : info.rule == PassRule::Variance ? "variance" : "count") << info.key;
    EXPECT_EQ(rows[k][4], info.meaning) << info.key;
  }
}
