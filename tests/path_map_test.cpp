// OpenJD pathmapping-1.0 rules: component-wise prefixes, Windows paths in any case and
// with either slash, the most specific rule first, and the rules file's mistakes.
#include <fstream>

#include <gtest/gtest.h>

#include "spindle/error.h"
#include "spindle/scene/path_map.h"
#include "test_support.h"

using namespace spindle;

TEST(PathMap, PosixPrefixesByComponent) {
  const PathMap m({{false, "/mnt/shared", "/data"}});
  EXPECT_EQ(m.map("/mnt/shared/shot/a.exr"), "/data/shot/a.exr");
  EXPECT_EQ(m.map("/mnt/shared"), "/data");
  EXPECT_EQ(m.map("/mnt/shared/"), "/data/");         // a trailing slash stays
  EXPECT_EQ(m.map("/mnt/sharedx/a.exr"), "/mnt/sharedx/a.exr");  // not a component prefix
  EXPECT_EQ(m.map("/mnt/Shared/a.exr"), "/mnt/Shared/a.exr");    // POSIX is case-sensitive
  EXPECT_EQ(m.map("relative/a.exr"), "relative/a.exr");
  EXPECT_EQ(m.map("/mnt//shared/./x/../y"), "/data/x/../y");     // '..' is not collapsed
}

TEST(PathMap, WindowsPathsInAnyCaseAndEitherSlash) {
  const PathMap m({{true, "Z:\\Shots", "/mnt/shots"}, {true, "\\\\fileserver\\projects", "/mnt/projects"}});
  EXPECT_EQ(m.map("Z:\\Shots\\seq010\\beauty_####.exr"), "/mnt/shots/seq010/beauty_####.exr");
  EXPECT_EQ(m.map("z:/shots/seq010/scene.yaml"), "/mnt/shots/seq010/scene.yaml");
  EXPECT_EQ(m.map("\\\\FileServer\\Projects\\a\\b.png"), "/mnt/projects/a/b.png");
  EXPECT_EQ(m.map("Y:\\Shots\\a.exr"), "Y:\\Shots\\a.exr");  // another drive
}

TEST(PathMap, MostSpecificRuleWinsThenFileOrder) {
  const PathMap m({{false, "/a", "/one"}, {false, "/a/b", "/two"}, {false, "/a/b", "/three"}});
  EXPECT_EQ(m.map("/a/b/c"), "/two/c");  // two components beat one; the first of equals
  EXPECT_EQ(m.map("/a/x"), "/one/x");
}

TEST(PathMap, RulesFileAndItsMistakes) {
  test::TempDir dir;
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = (dir.path / name).string();
    std::ofstream(path) << text;
    return path;
  };
  const std::string good = write("good.json", R"({"version": "pathmapping-1.0", "path_mapping_rules": [
    {"source_path_format": "windows", "source_path": "Z:\\shots", "destination_path": "/mnt/shots"}]})");
  EXPECT_EQ(PathMap::fromFile(good).map("Z:\\shots\\x.yaml"), "/mnt/shots/x.yaml");
  auto errorOf = [&](const std::string& text) {
    try {
      PathMap::fromFile(write("bad.json", text));
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(errorOf(R"({"version": "pathmapping-2.0", "path_mapping_rules": []})").find("bad.json:1:13: path mapping: version"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"version": "pathmapping-1.0", "path_mapping_rules": [{"source_path_format": "MAC", "source_path": "/a", "destination_path": "/b"}]})")
                .find("source_path_format must be WINDOWS or POSIX"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"version": "pathmapping-1.0", "path_mapping_rules": [{"source_path_format": "POSIX", "source_path": "/a", "destination_path": "b"}]})")
                .find("destination_path must be an absolute POSIX path"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"version": "pathmapping-1.0", "path_mapping_rules": [{"source_path_format": "POSIX", "source_path": "/a", "destination_path": "/b", "extra": 1}]})")
                .find("unknown key 'extra'"),
            std::string::npos);
  EXPECT_THROW(PathMap::fromFile((dir.path / "missing.json").string()), InputError);
  EXPECT_THROW(PathMap::fromFile(dir.path.string()), InputError);  // a folder: unreadable, exit 3
}
