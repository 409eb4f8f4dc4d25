// RunDeflater (image/run_deflate.h): every stream inflates with zlib, the reference
// inflater (and OpenEXR 3.1's), to its input, for data of every shape the encoder has a
// path for; runs shrink as they should; the same input gives the same bytes.
#include "image/run_deflate.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace spindle {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes deflated(RunDeflater& encoder, const Bytes& in) {
  Bytes out(RunDeflater::bound(in.size()));
  out.resize(encoder.compress(in.data(), in.size(), out.data(), out.size()));
  return out;
}

Bytes inflated(const Bytes& stream, size_t size) {
  Bytes back(size + 1);  // one more: a stream that decodes to too much fails
  uLongf length = back.size();
  const int rv = uncompress(back.data(), &length, stream.data(), stream.size());
  EXPECT_EQ(rv, Z_OK) << "zlib: " << rv;
  back.resize(length);
  return back;
}

void expectRoundTrip(const Bytes& in, const char* what) {
  RunDeflater encoder;
  const Bytes stream = deflated(encoder, in);
  EXPECT_LE(stream.size(), RunDeflater::bound(in.size())) << what;
  EXPECT_EQ(inflated(stream, in.size()), in) << what;
}

Bytes randomBytes(size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (auto& v : b) v = static_cast<std::uint8_t>(rng());
  return b;
}

/// What an EXR chunk of Cryptomatte looks like after the byte split and predictor:
/// runs of one byte, runs of a two-byte pattern, and noise between.
Bytes runsAndNoise(size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes b;
  while (b.size() < n) {
    const int kind = static_cast<int>(rng() % 4);
    const size_t len = 1 + rng() % (kind == 3 ? 40 : 2000);
    const auto x = static_cast<std::uint8_t>(rng()), y = static_cast<std::uint8_t>(rng());
    for (size_t k = 0; k < len && b.size() < n; ++k)
      b.push_back(kind == 0 ? 128 : kind == 1 ? (k % 2 ? x : y) : kind == 2 ? (k % 4 < 2 ? x : y) : static_cast<std::uint8_t>(rng()));
  }
  return b;
}

TEST(RunDeflate, EveryShapeOfInputInflatesToItself) {
  expectRoundTrip({}, "empty");
  expectRoundTrip({42}, "one byte");
  expectRoundTrip({1, 2, 3, 4, 5, 6, 7}, "shorter than a match");
  expectRoundTrip(Bytes(100000, 128), "one run");
  expectRoundTrip(Bytes(17, 0), "a run just past the 8-byte window");
  Bytes pair(300001);
  for (size_t k = 0; k < pair.size(); ++k) pair[k] = k % 2 ? 0x3f : 0x80;
  expectRoundTrip(pair, "a run of one two-byte value (a float id after the split)");
  expectRoundTrip(randomBytes(1 << 20, 1), "noise: stored blocks");
  expectRoundTrip(randomBytes(70000, 2), "noise just over a stored block's 65535 bytes");
  expectRoundTrip(randomBytes((16 << 20) + 100, 7), "a literal run longer than one symbol holds (16 MiB)");
  for (std::uint32_t seed = 0; seed < 20; ++seed) expectRoundTrip(runsAndNoise(1000 + 37000 * seed, seed), "runs and noise");
  // Many short runs: more symbols than one block holds (the encoder starts another).
  Bytes shortRuns;
  for (int k = 0; k < 400000; ++k) shortRuns.insert(shortRuns.end(), 9, static_cast<std::uint8_t>(k * 7));
  expectRoundTrip(shortRuns, "more symbols than a block");
  // Noise the Huffman codes shrink (few distinct bytes, skewed): dynamic blocks of
  // literals, some codes at the 15-bit limit.
  std::mt19937 rng(3);
  Bytes skewed(1 << 20);
  for (auto& v : skewed) {
    const std::uint32_t r = rng();
    v = static_cast<std::uint8_t>(r % 1000 ? 128 + static_cast<int>(r % 3) : r >> 24);
  }
  expectRoundTrip(skewed, "skewed literals");
}

TEST(RunDeflate, RunsShrinkToAFewBytesPerKilobyte) {
  RunDeflater encoder;
  EXPECT_LT(deflated(encoder, Bytes(1 << 20, 128)).size(), 4200u);  // 258-byte matches: ~1 byte each
  Bytes pair(1 << 20);
  for (size_t k = 0; k < pair.size(); ++k) pair[k] = k % 2 ? 0x3f : 0x80;
  EXPECT_LT(deflated(encoder, pair).size(), 4200u);
  const Bytes noise = randomBytes(1 << 16, 4);
  EXPECT_LE(deflated(encoder, noise).size(), noise.size() + 16);  // stored, not grown
}

TEST(RunDeflate, TheSameInputGivesTheSameBytesWhateverCameBefore) {
  const Bytes a = runsAndNoise(200000, 5), b = runsAndNoise(500000, 6);
  RunDeflater one, other;
  const Bytes first = deflated(one, a);
  deflated(one, b);
  EXPECT_EQ(deflated(one, a), first);
  EXPECT_EQ(deflated(other, a), first);
}

TEST(RunDeflate, TooLittleRoomIsRefusedBeforeWriting) {
  RunDeflater encoder;
  Bytes in(1000, 1), out(10);
  EXPECT_THROW(encoder.compress(in.data(), in.size(), out.data(), out.size()), std::length_error);
}

}  // namespace
}  // namespace spindle
