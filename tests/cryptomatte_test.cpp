// Cryptomatte, tested as a compositor's decoder reads it: the file read back through
// OpenImageIO, its manifest parsed, each name's matte gathered from the rank channels by
// the specification alone (name -> MurmurHash3 -> float id -> coverage), and held against
// exact coverage: the alpha of the same scene with that object alone, whose camera
// samples are the same ones.
#include <bit>
#include <cstdint>
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "sequence/frame_metadata.h"
#include "spindle/image/image_io.h"
#include "spindle/scene/cryptomatte.h"
#include "spindle/sequence/scene_check.h"
#include "spindle/support/atomic_file.h"
#include "test_support.h"

using namespace spindle;

TEST(Cryptomatte, HashesAndIdsFollowTheSpecification) {
  // MurmurHash3_x86_32, seed 0 (reference values of the algorithm).
  EXPECT_EQ(murmurHash3_32(""), 0u);
  EXPECT_EQ(murmurHash3_32("hello"), 0x248bfa47u);
  EXPECT_EQ(murmurHash3_32("Hello, world!"), 0xc0363e43u);
  EXPECT_EQ(murmurHash3_32("The quick brown fox jumps over the lazy dog"), 0x2e4ff723u);
  EXPECT_EQ(cryptomatteKey("CryptoObject"), "3ae39a5");
  EXPECT_EQ(cryptomatteKey("CryptoMaterial"), "be359d6");
  // The exponent is never 0 or 255: bit 23 flips.
  EXPECT_EQ(std::bit_cast<std::uint32_t>(cryptomatteFloat(0x00000000u)), 0x00800000u);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(cryptomatteFloat(0x807fffffu)), 0x80ffffffu);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(cryptomatteFloat(0x7f800001u)), 0x7f000001u);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(cryptomatteFloat(0xff812345u)), 0xff012345u);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(cryptomatteFloat(0x3f800000u)), 0x3f800000u);
  EXPECT_EQ(cryptomatteHex(cryptomatteId("ground")), "c5b51ede");
}

namespace {

/// A red ball sweeping right under motion blur, a blue one beside it (never overlapping
/// on screen), on a ground; a transparent film. `only`: that object alone, no ground.
std::string cryptoScene(const std::string& only = "", const std::string& crypto = "{layers: [object, material], levels: 6}") {
  std::string yaml = R"(render:
  resolution: [96, 64]
  samples: 16
  film: {transparent: true}
  cryptomatte: )" + crypto + R"(
  motion_blur: {shutter: 0.5}
camera: {position: [0, -8, 2], look_at: [0, 0, 0.8], fov: 40, aperture_radius: 0.05, focus_distance: 8}
lights: [{type: point, position: [3, -4, 5], intensity: 60}]
materials: {red: {color: [0.8, 0.1, 0.1]}, blue: {color: [0.1, 0.2, 0.8]}, "glänzend \"x\"": {color: [0.5, 0.5, 0.5]}}
shapes: {ball: {profile: [[0, 0], [0.5, 0.15], [0.6, 0.6], [0.5, 1.05], [0, 1.2]], smooth: true}}
objects:
)";
  const std::string left = R"(  - name: left
    shape: ball
    material: red
    translation: {keys: [{frame: 1, value: [-1.5, 0, 0]}, {frame: 2, value: [-0.5, 0, 0]}]}
)";
  const std::string right = R"(  - name: "right ball, ünïcode"
    shape: ball
    material: "glänzend \"x\""
    translation: [0.9, 0.5, 0]
)";
  if (only.empty()) return yaml + left + right + "ground: {height: 0, material: blue}\n";
  return yaml + (only == "left" ? left : right);
}

/// A decoder written from the specification: the layer named `layer` in the header, its
/// manifest, and each name's matte per pixel.
struct Decoded {
  std::map<std::string, std::uint32_t> manifest;  // name -> the id's bits
  std::map<std::string, std::vector<float>> mattes;
  std::vector<float> alpha;
};

std::string unescapeJson(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) out += (s[i] == '\\' && i + 1 < s.size()) ? s[++i] : s[i];
  return out;
}

Decoded decode(const ImageData& image, const std::string& layer) {
  Decoded d;
  std::string key;
  for (const auto& [name, value] : image.attributes)
    if (name.rfind("cryptomatte/", 0) == 0 && name.size() > 17 && name.compare(name.size() - 5, 5, "/name") == 0 && value == layer)
      key = name.substr(12, name.size() - 17);
  EXPECT_EQ(key.size(), 7u) << "no header key names " << layer;
  EXPECT_EQ(image.attributes.at("cryptomatte/" + key + "/hash"), "MurmurHash3_32");
  EXPECT_EQ(image.attributes.at("cryptomatte/" + key + "/conversion"), "uint32_to_float32");
  const std::string manifest = image.attributes.at("cryptomatte/" + key + "/manifest");
  const std::regex entry(R"re("((?:[^"\\]|\\.)*)":"([0-9a-f]{8})")re");
  for (auto it = std::sregex_iterator(manifest.begin(), manifest.end(), entry); it != std::sregex_iterator(); ++it)
    d.manifest[unescapeJson((*it)[1].str())] = static_cast<std::uint32_t>(std::stoul((*it)[2].str(), nullptr, 16));
  std::vector<std::pair<int, int>> ranks;  // (id channel, coverage channel)
  for (int set = 0;; ++set) {
    char prefix[64];
    std::snprintf(prefix, sizeof prefix, "%s%02d.", layer.c_str(), set);
    const int r = image.channel(std::string(prefix) + "R");
    if (r < 0) break;
    ranks.emplace_back(r, image.channel(std::string(prefix) + "G"));
    ranks.emplace_back(image.channel(std::string(prefix) + "B"), image.channel(std::string(prefix) + "A"));
  }
  EXPECT_EQ(ranks.size(), 6u);
  const size_t n = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  for (const auto& [name, bits] : d.manifest) {
    std::vector<float>& m = d.mattes[name];
    m.assign(n, 0.0f);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        for (const auto& [idc, covc] : ranks)
          if (std::bit_cast<std::uint32_t>(image.at(x, y, idc)) == bits) m[static_cast<size_t>(y * image.width + x)] += image.at(x, y, covc);
  }
  const int a = image.channel("A");
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) d.alpha.push_back(image.at(x, y, a));
  return d;
}

ImageData writeAndRead(const std::string& yaml, int frame, const test::TempDir& dir, const std::string& name) {
  const SceneDesc scene = loadSceneFromString(yaml, "crypto.yaml");
  const Framebuffer fb = Renderer(scene, RenderOptions{}).render(frame);
  const std::string path = (dir.path / name).string();
  writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Exr, fb, scene.render, frameMetadata(scene, frame)); });
  return readImage(path);
}

}  // namespace

TEST(Cryptomatte, MattesMatchExactCoverageUnderMotionBlurAndDepthOfField) {
  test::TempDir dir;
  for (int frame : {1, 2}) {
    const Decoded objects = decode(writeAndRead(cryptoScene(), frame, dir, "all.exr"), "CryptoObject");
    const Decoded materials = decode(writeAndRead(cryptoScene(), frame, dir, "all.exr"), "CryptoMaterial");
    ASSERT_EQ(objects.manifest.size(), 3u);
    EXPECT_EQ(objects.manifest.count("right ball, ünïcode"), 1u);
    EXPECT_EQ(objects.manifest.at("ground"), std::bit_cast<std::uint32_t>(cryptomatteId("ground")));
    ASSERT_EQ(materials.manifest.size(), 3u);
    EXPECT_EQ(materials.manifest.count("glänzend \"x\""), 1u);
    // The ranks' coverage sums to the alpha (a transparent film), in both layers.
    for (const Decoded* d : {&objects, &materials})
      for (size_t p = 0; p < d->alpha.size(); ++p) {
        float sum = 0;
        for (const auto& [name, m] : d->mattes) sum += m[p];
        ASSERT_NEAR(sum, d->alpha[p], 2e-6f) << "pixel " << p;
      }
    // Each ball's matte is its coverage: the alpha of that ball alone, sample for sample.
    for (const std::string object : {"left", "right ball, ünïcode"}) {
      const Decoded alone = decode(writeAndRead(cryptoScene(object == "left" ? "left" : "right"), frame, dir, "alone.exr"), "CryptoObject");
      const std::vector<float>& matte = objects.mattes.at(object);
      int edges = 0;
      for (size_t p = 0; p < matte.size(); ++p) {
        ASSERT_NEAR(matte[p], alone.alpha[p], 1e-6f) << object << " pixel " << p;
        edges += alone.alpha[p] > 0 && alone.alpha[p] < 1;
      }
      EXPECT_GT(edges, 30) << object << ": the test needs soft edges (blur, focus) to mean anything";
    }
    // The material layer: red is the left ball's, the other material the right ball's.
    for (size_t p = 0; p < objects.alpha.size(); ++p) {
      ASSERT_NEAR(materials.mattes.at("red")[p], objects.mattes.at("left")[p], 1e-6f);
      ASSERT_NEAR(materials.mattes.at("glänzend \"x\"")[p], objects.mattes.at("right ball, ünïcode")[p], 1e-6f);
    }
  }
}

TEST(Cryptomatte, RanksComeInDecreasingCoverageAndTheSameBitsForAnyThreads) {
  const std::string yaml = cryptoScene("", "{layers: [object], levels: 4}");
  const Framebuffer a = test::renderOne(yaml, 1, 1, 8), b = test::renderOne(yaml, 1, 2, 16);
  EXPECT_TRUE(test::sameBits(a.crypto(CryptomatteKind::Object).interleaved(), b.crypto(CryptomatteKind::Object).interleaved()));
  EXPECT_TRUE(a.crypto(CryptomatteKind::Material).empty());
  ASSERT_EQ(a.crypto(CryptomatteKind::Object).ranks(), 4);
  const PixelPlane c = a.crypto(CryptomatteKind::Object).interleaved();
  int twoIds = 0;
  for (size_t p = 0; p < a.pixelCount(); ++p) {
    const float* r = &c[8 * p];
    for (int k = 1; k < 4; ++k) ASSERT_GE(r[2 * k - 1], r[2 * k + 1]);
    twoIds += r[3] > 0;
  }
  EXPECT_GT(twoIds, 20);  // edges against the ground hold two ids
  // A framebuffer rendered into again holds that frame's ranks only (the film writes
  // the ranks a pixel reached, not zeros past them).
  const SceneDesc scene = loadSceneFromString(yaml, "test.yaml");
  RenderOptions options;
  options.threads = 1;
  Renderer renderer(scene, options);
  Framebuffer again = renderer.newFramebuffer();
  renderer.renderInto(1, again, nullptr, nullptr, nullptr);
  renderer.renderInto(2, again, nullptr, nullptr, nullptr);
  EXPECT_TRUE(test::sameBits(again.crypto(CryptomatteKind::Object).interleaved(),
                             renderer.render(2).crypto(CryptomatteKind::Object).interleaved()));
  // The mattes take nothing from the beauty: the same pixels without them.
  EXPECT_TRUE(test::sameBits(a.rgba, test::renderOne(cryptoScene("", "false"), 1, 1, 8).rgba));
}

TEST(Cryptomatte, BadSettingsAreErrorsAtTheirKey) {
  auto error = [](const std::string& crypto) {
    try {
      loadSceneFromString(cryptoScene("", crypto), "bad.yaml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("{levels: 5}").find("bad.yaml:5:"), std::string::npos);
  EXPECT_NE(error("{levels: 5}").find("odd"), std::string::npos);
  EXPECT_NE(error("{levels: 18}").find("levels"), std::string::npos);
  EXPECT_NE(error("{levels: 0}").find("levels"), std::string::npos);
  EXPECT_NE(error("{layers: [object, asset]}").find("asset"), std::string::npos);
  EXPECT_NE(error("{layers: [object, object]}").find("twice"), std::string::npos);
  EXPECT_NE(error("{layers: []}").find("layers"), std::string::npos);
  EXPECT_NE(error("{colour: 1}").find("colour"), std::string::npos);
  EXPECT_EQ(error("true"), "no error");
  EXPECT_TRUE(loadSceneFromString(cryptoScene("", "true"), "x.yaml").render.cryptomatte.material);
  EXPECT_FALSE(loadSceneFromString(cryptoScene("", "false"), "x.yaml").render.cryptomatte.any());
}

TEST(Cryptomatte, WarningsForPngOnlyAndForNamesThatShareAnId) {
  const SceneDesc scene = loadSceneFromString(cryptoScene(), "x.yaml");
  auto has = [](const std::vector<std::string>& w, const std::string& text) {
    return std::any_of(w.begin(), w.end(), [&](const std::string& s) { return s.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(has(runWarnings(scene, {ImageFormat::Png}, {1}), "cryptomatte is written to EXR only"));
  EXPECT_FALSE(has(runWarnings(scene, {ImageFormat::Exr, ImageFormat::Png}, {1}), "cryptomatte"));
  // obj5041 and obj13556 share MurmurHash3 77d5d751.
  std::string yaml = cryptoScene();
  const size_t at = yaml.find("  - name: left");
  yaml.insert(at, "  - {name: obj5041, shape: ball, translation: [5, 9, 0]}\n  - {name: obj13556, shape: ball, translation: [-5, 9, 0]}\n");
  const std::vector<std::string> w = runWarnings(loadSceneFromString(yaml, "x.yaml"), {ImageFormat::Exr}, {1});
  EXPECT_TRUE(has(w, "'obj13556' and 'obj5041' hash to one id (77d5d751)")) << (w.empty() ? "" : w.back());
  // One name for two surfaces: an object called ground beside the ground plane; a
  // material called default beside the default one.
  std::string shared = cryptoScene();
  shared.replace(shared.find("  - name: left"), 0, "  - {name: ground, shape: ball, translation: [5, 9, 0]}\n  - {name: bare, shape: ball, translation: [-5, 9, 0]}\n");
  shared.replace(shared.find("materials: {"), 12, "materials: {default: {color: [1, 1, 1]}, ");
  shared.replace(shared.find("material: red"), 13, "material: default");
  const std::vector<std::string> s = runWarnings(loadSceneFromString(shared, "x.yaml"), {ImageFormat::Exr}, {1});
  EXPECT_TRUE(has(s, "in CryptoObject 'ground' is an object's name and the ground plane's"));
  EXPECT_TRUE(has(s, "in CryptoMaterial 'default' is a material's name and the default material's"));
  EXPECT_FALSE(has(w, "is an object's name"));
}

// A surface seen only where it is fully cut out (geometry_opacity 0) covers nothing, and
// gets no id: the ranks hold (0, 0) there, not its id at coverage 0.
TEST(Cryptomatte, AFullyCutOutSurfaceGetsNoId) {
  std::string yaml = cryptoScene("left");
  yaml.replace(yaml.find("materials: {red: {color: [0.8, 0.1, 0.1]}"), 41, "materials: {red: {base_color: [0.8, 0.1, 0.1], geometry_opacity: 0}");
  const Framebuffer fb = test::renderOne(yaml, 1, 1, 8);
  const PixelPlane c = fb.crypto(CryptomatteKind::Object).interleaved();
  for (size_t p = 0; p < fb.pixelCount(); ++p) ASSERT_EQ(c[12 * p], 0.0f) << "pixel " << p;
  EXPECT_EQ(fb.crypto(CryptomatteKind::Object).find(0), nullptr);  // no rank made at all
}

// At the default ZIP level a frame with Cryptomatte is deflated by Spindle's run encoder
// (image/run_deflate.h), a set zip_level by libdeflate: the same values either way,
// through OpenImageIO's reader (OpenEXR's zlib inflater), in ZIP's and ZIPS's chunks.
TEST(Cryptomatte, TheRunEncodersChunksHoldTheSameValuesAsLibdeflates) {
  test::TempDir dir;
  for (const std::string compression : {"zip", "zips"}) {
    auto withExr = [&](const std::string& level) {
      std::string yaml = cryptoScene();
      yaml.replace(yaml.find("  motion_blur:"), 0, "  passes: [depth]\n  exr: {compression: " + compression + level + "}\n");
      return yaml;
    };
    const ImageData runs = writeAndRead(withExr(""), 1, dir, compression + "_runs.exr");
    const ImageData level = writeAndRead(withExr(", zip_level: 4"), 1, dir, compression + "_level.exr");
    ASSERT_EQ(runs.channels, level.channels);
    ASSERT_EQ(runs.channels.size(), 4u + 1 + 24);
    for (size_t c = 0; c < runs.channels.size(); ++c)
      for (int y = 0; y < runs.height; ++y)
        for (int x = 0; x < runs.width; ++x)
          ASSERT_EQ(std::bit_cast<std::uint32_t>(runs.at(x, y, static_cast<int>(c))),
                    std::bit_cast<std::uint32_t>(level.at(x, y, static_cast<int>(c))))
              << compression << ": " << runs.channels[c] << " at " << x << "," << y;
    const auto runBytes = std::filesystem::file_size(dir.path / (compression + "_runs.exr"));
    const auto levelBytes = std::filesystem::file_size(dir.path / (compression + "_level.exr"));
    EXPECT_NE(runBytes, levelBytes) << compression << ": the two encoders wrote the same file";
    EXPECT_LT(runBytes, 2 * levelBytes) << compression;
  }
  // Under a lossy compression zip_level sets the data part's level: libdeflate's there too.
  auto pxr24 = [&](const std::string& level) {
    std::string yaml = cryptoScene();
    yaml.replace(yaml.find("  motion_blur:"), 0, "  exr: {compression: pxr24" + level + "}\n");
    return yaml;
  };
  const ImageData runs = writeAndRead(pxr24(""), 1, dir, "pxr24_runs.exr");
  const ImageData level = writeAndRead(pxr24(", zip_level: 4"), 1, dir, "pxr24_level.exr");
  for (size_t c = 0; c < runs.channels.size(); ++c) {
    if (runs.channels[c].rfind("Crypto", 0) != 0) continue;
    for (int y = 0; y < runs.height; ++y)
      for (int x = 0; x < runs.width; ++x)
        ASSERT_EQ(std::bit_cast<std::uint32_t>(runs.at(x, y, static_cast<int>(c))),
                  std::bit_cast<std::uint32_t>(level.at(x, y, level.channel(runs.channels[c]))));
  }
  EXPECT_NE(std::filesystem::file_size(dir.path / "pxr24_runs.exr"), std::filesystem::file_size(dir.path / "pxr24_level.exr"));
}

// Every lossless compression that keeps the mattes in the frame's one part (OpenEXR's
// own pipeline) writes the same ids and coverage as ZIP: the ranks no pixel reached are
// written as zeros there too. (B44 is lossy for halves only; DWA in one part reaches the
// mattes, which render warns of: the multi-part test below.)
TEST(Cryptomatte, EveryCompressionOfOnePartHoldsTheSameMattes) {
  test::TempDir dir;
  auto withExr = [&](const std::string& exr) {
    std::string yaml = cryptoScene();
    yaml.replace(yaml.find("  motion_blur:"), 0, "  exr: " + exr + "\n");
    return yaml;
  };
  const ImageData zip = writeAndRead(withExr("{compression: zip}"), 1, dir, "zip.exr");
  for (const std::string exr : {"{compression: none}", "{compression: rle}", "{compression: piz}",
                                "{compression: b44, parts: single}"}) {
    const ImageData other = writeAndRead(withExr(exr), 1, dir, "other.exr");
    int compared = 0;
    for (size_t c = 0; c < zip.channels.size(); ++c) {
      if (zip.channels[c].rfind("Crypto", 0) != 0) continue;
      const int k = other.channel(zip.channels[c]);
      ASSERT_GE(k, 0) << exr << ": " << zip.channels[c];
      for (int y = 0; y < zip.height; ++y)
        for (int x = 0; x < zip.width; ++x)
          ASSERT_EQ(std::bit_cast<std::uint32_t>(other.at(x, y, k)), std::bit_cast<std::uint32_t>(zip.at(x, y, static_cast<int>(c))))
              << exr << ": " << zip.channels[c] << " at " << x << "," << y;
      ++compared;
    }
    EXPECT_EQ(compared, 24) << exr;
  }
}

// render.exr.parts: under a lossy compression the data (passes, Cryptomatte) goes to a
// ZIP part of its own and equals a lossless render's bit for bit; the colour part is the
// lossy one. The frame check walks both parts' chunks.
TEST(ExrParts, DataStaysLosslessUnderLossyCompression) {
  test::TempDir dir;
  const std::string base = cryptoScene();
  auto withExr = [&](const std::string& exr) {
    std::string yaml = base;
    yaml.replace(yaml.find("  motion_blur:"), 0, "  passes: [depth, normal, albedo, id, vectors]\n  exr: " + exr + "\n");
    return yaml;
  };
  const ImageData lossless = writeAndRead(withExr("{compression: zip}"), 1, dir, "zip.exr");
  EXPECT_EQ(lossless.attributes.count("oiio:subimages") ? lossless.attributes.at("oiio:subimages") : "1", "1");
  for (const std::string compression : {"dwaa", "dwab", "pxr24", "b44"}) {
    const ImageData lossy = writeAndRead(withExr("{compression: " + compression + "}"), 1, dir, compression + ".exr");
    ASSERT_EQ(lossy.attributes.at("oiio:subimages"), "2") << compression;
    ASSERT_EQ(lossy.channels.size(), lossless.channels.size()) << compression;
    int compared = 0;
    for (size_t c = 0; c < lossless.channels.size(); ++c) {
      const std::string& name = lossless.channels[c];
      if (name == "R" || name == "G" || name == "B" || name == "A") continue;
      const int k = lossy.channel(name);
      ASSERT_GE(k, 0) << compression << ": " << name;
      for (int y = 0; y < lossless.height; ++y)
        for (int x = 0; x < lossless.width; ++x)
          ASSERT_EQ(std::bit_cast<std::uint32_t>(lossy.at(x, y, k)), std::bit_cast<std::uint32_t>(lossless.at(x, y, static_cast<int>(c))))
              << compression << ": " << name << " at " << x << "," << y;
      ++compared;
    }
    EXPECT_EQ(compared, 1 + 3 + 3 + 1 + 4 + 24) << compression;
    EXPECT_TRUE(inspectFrameFile((dir.path / (compression + ".exr")).string(), ImageFormat::Exr).damage.empty()) << compression;
    // Cut inside the second part: told as damage of that part.
    const std::string cut = (dir.path / (compression + "_cut.exr")).string();
    std::filesystem::copy_file(dir.path / (compression + ".exr"), cut);
    std::filesystem::resize_file(cut, std::filesystem::file_size(cut) - 200);
    const std::string damage = inspectFrameFile(cut, ImageFormat::Exr).damage;
    EXPECT_NE(damage.find("part 2 of 2"), std::string::npos) << compression << ": " << damage;
  }
  // parts: single keeps one part (and a lossy compression then reaches the data, with a warning).
  const std::string single = withExr("{compression: dwaa, parts: single}");
  const ImageData one = writeAndRead(single, 1, dir, "single.exr");
  EXPECT_EQ(one.attributes.count("oiio:subimages") ? one.attributes.at("oiio:subimages") : std::string("1"), "1");
  const std::vector<std::string> w = runWarnings(loadSceneFromString(single, "x.yaml"), {ImageFormat::Exr}, {1});
  EXPECT_TRUE(std::any_of(w.begin(), w.end(), [](const std::string& s) { return s.find("parts: single") != std::string::npos; }));
  // parts: multi under a lossless compression: two parts too.
  EXPECT_EQ(writeAndRead(withExr("{compression: piz, parts: multi}"), 1, dir, "piz.exr").attributes.at("oiio:subimages"), "2");
}
