// RunDeflater (run_deflate.h): greedy matches (runs 1, 2 and 4 bytes back; hashed 8-byte
// repeats within the window), dynamic Huffman blocks of up to kBlockSymbols symbols, a
// stored block where that is smaller.
#include "image/run_deflate.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <stdexcept>

#include "image/deflate.h"

namespace spindle {

namespace {

constexpr size_t kMinMatch = 3, kMaxMatch = 258;
constexpr size_t kBlockSymbols = size_t{1} << 17;
constexpr size_t kStoredMax = 65535;  // a stored block's most bytes
constexpr int kLitLenCodes = 286, kDistCodes = 30, kCodeLengthCodes = 19;
constexpr int kEndOfBlock = 256;
constexpr std::uint32_t kMatch = 1u << 31;  // a symbol's flag: a match (distance << 9 | length), else a run of literals
constexpr size_t kMaxLiteralRun = size_t{1} << 24;

/// The distances looked at for runs.
constexpr std::array<size_t, 3> kDistances = {1, 2, 4};
constexpr size_t kWindow = 32768;
constexpr int kHashBits = 14;

struct DistanceCode {
  std::uint32_t code, extraBits, extra;
};
/// Distance 1..32768 → its code and extra bits (RFC 1951, 3.2.5).
DistanceCode distanceCode(std::uint32_t d) {
  if (d <= 4) return {d - 1, 0, 0};
  const std::uint32_t v = d - 1;
  const int e = 31 - std::countl_zero(v);  // v's highest bit
  return {static_cast<std::uint32_t>(2 * e) + ((v >> (e - 1)) & 1u), static_cast<std::uint32_t>(e - 1), v & ((1u << (e - 1)) - 1)};
}

struct LengthCode {
  std::uint16_t symbol = 0;
  std::uint8_t extraBits = 0;
  std::uint16_t extra = 0;
};

/// Length 3..258 → its literal/length symbol and extra bits (RFC 1951, 3.2.5).
constexpr std::array<LengthCode, kMaxMatch + 1> makeLengthCodes() {
  constexpr std::array<std::uint16_t, 29> base = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                                  31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  constexpr std::array<std::uint8_t, 29> extraBits = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                      2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  std::array<LengthCode, kMaxMatch + 1> codes{};
  for (size_t len = kMinMatch; len <= kMaxMatch; ++len) {
    size_t k = 0;
    while (k + 1 < base.size() && base[k + 1] <= len) ++k;
    codes[len] = {static_cast<std::uint16_t>(257 + k), extraBits[k], static_cast<std::uint16_t>(len - base[k])};
  }
  return codes;
}
constexpr std::array<LengthCode, kMaxMatch + 1> kLengthCodes = makeLengthCodes();

/// The order in which the code-length code's lengths are sent (RFC 1951, 3.2.7).
constexpr std::array<int, kCodeLengthCodes> kCodeLengthOrder = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};

std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

/// How many bytes from `a` equal those from `b` (which may overlap it), at most `limit`.
size_t commonLength(const std::uint8_t* a, const std::uint8_t* b, size_t limit) {
  size_t len = 0;
  for (; len + 8 <= limit; len += 8)
    if (const std::uint64_t x = load64(a + len) ^ load64(b + len)) return len + static_cast<size_t>(std::countr_zero(x)) / 8;
  while (len < limit && a[len] == b[len]) ++len;
  return len;
}

/// Bit j set where a[j] == b[j], for j < 16.
std::uint32_t equalBytes16(const std::uint8_t* a, const std::uint8_t* b) {
  std::uint32_t mask = 0;
  for (int w = 0; w < 2; ++w) {
    const std::uint64_t x = load64(a + 8 * w) ^ load64(b + 8 * w);
    // 0x80 in each byte of x that is 0 (exact: no carries between bytes), gathered to bits.
    constexpr std::uint64_t kLow7 = 0x7f7f7f7f7f7f7f7fULL;
    const std::uint64_t zero = ~(((x & kLow7) + kLow7) | x | kLow7);
    mask |= static_cast<std::uint32_t>(((zero >> 7) * 0x0102040810204080ULL) >> 56) << (8 * w);
  }
  return mask;
}

/// Bit j set where bits j..j+7 of `eq` are all set.
std::uint32_t runsOfEight(std::uint32_t eq) {
  eq &= eq >> 1;
  eq &= eq >> 2;
  eq &= eq >> 4;
  return eq;
}

/// Huffman code lengths for `freq` (`n` symbols), none longer than `limit`; unused
/// symbols get 0. Two symbols at least must be used (the callers see to it), so that
/// the code is complete. A tree too deep (a block of a few very common bytes) is built
/// again with every count raised to a floor, which flattens it; the floor doubles until
/// the tree fits.
void huffmanLengths(const std::uint32_t* freq, int n, int limit, std::uint8_t* lengths) {
  std::array<std::pair<std::uint64_t, int>, kLitLenCodes> leaves;
  std::array<std::uint64_t, 2 * kLitLenCodes> weight;
  std::array<int, 2 * kLitLenCodes> parent, depth;
  std::fill(lengths, lengths + n, std::uint8_t{0});
  int m = 0;
  std::uint64_t total = 0;
  for (int s = 0; s < n; ++s)
    if (freq[s] > 0) leaves[static_cast<size_t>(m++)] = {freq[s], s}, total += freq[s];
  std::sort(leaves.begin(), leaves.begin() + m);
  std::uint64_t floor = 0;
  for (;;) {
    // Two queues: the sorted leaves (nodes 0..m-1) and the internal nodes, made in order
    // of weight (m..2m-2); each step joins the two lightest. A floor keeps the order.
    for (int k = 0; k < m; ++k) weight[static_cast<size_t>(k)] = std::max(leaves[static_cast<size_t>(k)].first, floor);
    int leaf = 0, inner = m;
    auto lightest = [&](int made) {
      if (leaf < m && (inner >= made || weight[static_cast<size_t>(leaf)] <= weight[static_cast<size_t>(inner)])) return leaf++;
      return inner++;
    };
    for (int made = m; made < 2 * m - 1; ++made) {
      const int a = lightest(made), b = lightest(made);
      weight[static_cast<size_t>(made)] = weight[static_cast<size_t>(a)] + weight[static_cast<size_t>(b)];
      parent[static_cast<size_t>(a)] = parent[static_cast<size_t>(b)] = made;
    }
    depth[static_cast<size_t>(2 * m - 2)] = 0;
    int deepest = 0;
    for (int k = 2 * m - 3; k >= 0; --k) {
      depth[static_cast<size_t>(k)] = depth[static_cast<size_t>(parent[static_cast<size_t>(k)])] + 1;
      deepest = std::max(deepest, depth[static_cast<size_t>(k)]);
    }
    if (deepest <= limit) {
      for (int k = 0; k < m; ++k)
        lengths[leaves[static_cast<size_t>(k)].second] = static_cast<std::uint8_t>(depth[static_cast<size_t>(k)]);
      return;
    }
    floor = floor == 0 ? std::max<std::uint64_t>(1, total >> (limit - 3)) : 2 * floor;
  }
}

/// The bits of a byte in reverse order.
constexpr std::array<std::uint8_t, 256> makeReversedBytes() {
  std::array<std::uint8_t, 256> r{};
  for (unsigned v = 0; v < 256; ++v)
    for (unsigned b = 0; b < 8; ++b) r[v] = static_cast<std::uint8_t>(r[v] | (((v >> b) & 1u) << (7 - b)));
  return r;
}
constexpr std::array<std::uint8_t, 256> kReversedBytes = makeReversedBytes();

/// Canonical codes for `lengths` (RFC 1951, 3.2.2), bit-reversed: deflate sends a
/// Huffman code's first bit first, in a stream packed from each byte's low bit.
void canonicalCodes(const std::uint8_t* lengths, int n, std::uint16_t* codes) {
  std::array<int, 16> count{};
  for (int s = 0; s < n; ++s) ++count[lengths[s]];
  count[0] = 0;
  std::array<int, 16> next{};
  for (int bits = 1, code = 0; bits < 16; ++bits) next[static_cast<size_t>(bits)] = code = (code + count[static_cast<size_t>(bits - 1)]) << 1;
  for (int s = 0; s < n; ++s) {
    const int len = lengths[s];
    if (len == 0) continue;
    const auto code = static_cast<std::uint32_t>(next[static_cast<size_t>(len)]++);
    const std::uint32_t reversed = (static_cast<std::uint32_t>(kReversedBytes[code & 0xff]) << 8) | kReversedBytes[code >> 8];
    codes[s] = static_cast<std::uint16_t>(reversed >> (16 - len));
  }
}

/// Bits packed from each byte's low bit, as deflate sends them.
class BitWriter {
 public:
  explicit BitWriter(std::uint8_t* out) : out_(out) {}
  void put(std::uint32_t bits, int n) {  // n <= 32
    // Branch-free: the buffer's whole bytes are stored (8 bytes written, `count_ / 8`
    // kept), the rest stays; bound() leaves room for the overshoot.
    buffer_ |= static_cast<std::uint64_t>(bits) << count_;
    count_ += n;
    std::memcpy(out_, &buffer_, 8);
    out_ += count_ >> 3;
    buffer_ >>= count_ & ~7;
    count_ &= 7;
  }
  /// The bits so far up to a whole byte (zeros after them), as a stored block needs.
  void alignToByte() {
    for (; count_ > 0; count_ -= 8) *out_++ = static_cast<std::uint8_t>(buffer_), buffer_ >>= 8;
    count_ = 0, buffer_ = 0;
  }
  void bytes(const std::uint8_t* data, size_t n) {  // after alignToByte
    if (n == 0) return;  // (an empty input's data may be null)
    std::memcpy(out_, data, n);
    out_ += n;
  }
  std::uint8_t* end() const { return out_; }

 private:
  std::uint8_t* out_;
  std::uint64_t buffer_ = 0;
  int count_ = 0;
};

/// One block's Huffman codes: literal/length, distance and code-length codes, and the
/// code lengths of the first two as the block's header sends them.
struct BlockCodes {
  std::array<std::uint8_t, kLitLenCodes> litLenLength{};
  std::array<std::uint16_t, kLitLenCodes> litLenCode{};
  std::array<std::uint8_t, kDistCodes> distLength{};
  std::array<std::uint16_t, kDistCodes> distCode{};
  std::array<std::uint8_t, kCodeLengthCodes> codeLengthLength{};
  std::array<std::uint16_t, kCodeLengthCodes> codeLengthCode{};
  int litLenCount = 0, distCount = 0, codeLengthCount = 0;  // HLIT + 257, HDIST + 1, HCLEN + 4
  std::array<std::uint8_t, kLitLenCodes + kDistCodes> header{};  // code-length symbols (0..18)
  std::array<std::uint8_t, kLitLenCodes + kDistCodes> headerExtra{};
  int headerSymbols = 0;
  std::uint64_t headerBits = 0;  // HLIT .. the last code length

  void build(const std::array<std::uint32_t, kLitLenCodes>& litLenFreq, std::array<std::uint32_t, kDistCodes> distFreq) {
    huffmanLengths(litLenFreq.data(), kLitLenCodes, 15, litLenLength.data());
    // A block without matches still sends a complete distance code (two codes of one
    // bit): some inflaters refuse an empty one.
    if (std::count_if(distFreq.begin(), distFreq.end(), [](std::uint32_t f) { return f > 0; }) < 2)
      for (size_t d = 0; d < 2; ++d) distFreq[d] = std::max<std::uint32_t>(distFreq[d], 1);
    huffmanLengths(distFreq.data(), kDistCodes, 15, distLength.data());
    canonicalCodes(litLenLength.data(), kLitLenCodes, litLenCode.data());
    canonicalCodes(distLength.data(), kDistCodes, distCode.data());
    litLenCount = kLitLenCodes;
    while (litLenCount > 257 && litLenLength[static_cast<size_t>(litLenCount - 1)] == 0) --litLenCount;
    distCount = kDistCodes;
    while (distCount > 1 && distLength[static_cast<size_t>(distCount - 1)] == 0) --distCount;
    // Both codes' lengths, one sequence, run-length coded (16: the last length again
    // 3-6 times; 17: 3-10 zeros; 18: 11-138 zeros).
    std::array<std::uint8_t, kLitLenCodes + kDistCodes> all{};
    std::copy_n(litLenLength.begin(), litLenCount, all.begin());
    std::copy_n(distLength.begin(), distCount, all.begin() + litLenCount);
    const int total = litLenCount + distCount;
    headerSymbols = 0;
    auto emit = [&](int symbol, int extra) {
      header[static_cast<size_t>(headerSymbols)] = static_cast<std::uint8_t>(symbol);
      headerExtra[static_cast<size_t>(headerSymbols++)] = static_cast<std::uint8_t>(extra);
    };
    for (int i = 0; i < total;) {
      const std::uint8_t v = all[static_cast<size_t>(i)];
      int run = 1;
      while (i + run < total && all[static_cast<size_t>(i + run)] == v) ++run;
      i += run;
      if (v == 0) {
        for (; run >= 11; run -= std::min(run, 138)) emit(18, std::min(run, 138) - 11);
        for (; run >= 3; run -= std::min(run, 10)) emit(17, std::min(run, 10) - 3);
      } else {
        emit(v, 0), --run;
        for (; run >= 3; run -= std::min(run, 6)) emit(16, std::min(run, 6) - 3);
      }
      for (; run > 0; --run) emit(v, 0);
    }
    std::array<std::uint32_t, kCodeLengthCodes> codeLengthFreq{};
    for (int k = 0; k < headerSymbols; ++k) ++codeLengthFreq[header[static_cast<size_t>(k)]];
    if (std::count_if(codeLengthFreq.begin(), codeLengthFreq.end(), [](std::uint32_t f) { return f > 0; }) < 2)
      for (size_t s = 0; s < 2; ++s) codeLengthFreq[s] = std::max<std::uint32_t>(codeLengthFreq[s], 1);
    huffmanLengths(codeLengthFreq.data(), kCodeLengthCodes, 7, codeLengthLength.data());
    canonicalCodes(codeLengthLength.data(), kCodeLengthCodes, codeLengthCode.data());
    codeLengthCount = kCodeLengthCodes;
    while (codeLengthCount > 4 && codeLengthLength[static_cast<size_t>(kCodeLengthOrder[static_cast<size_t>(codeLengthCount - 1)])] == 0)
      --codeLengthCount;
    headerBits = 5 + 5 + 4 + 3 * static_cast<std::uint64_t>(codeLengthCount);
    for (int k = 0; k < headerSymbols; ++k) headerBits += codeLengthLength[header[static_cast<size_t>(k)]] + extraBitsOf(header[static_cast<size_t>(k)]);
  }

  static int extraBitsOf(int codeLengthSymbol) { return codeLengthSymbol == 16 ? 2 : codeLengthSymbol == 17 ? 3 : codeLengthSymbol == 18 ? 7 : 0; }

  void writeHeader(BitWriter& bits) const {
    bits.put(static_cast<std::uint32_t>(litLenCount - 257), 5);
    bits.put(static_cast<std::uint32_t>(distCount - 1), 5);
    bits.put(static_cast<std::uint32_t>(codeLengthCount - 4), 4);
    for (int k = 0; k < codeLengthCount; ++k) bits.put(codeLengthLength[static_cast<size_t>(kCodeLengthOrder[static_cast<size_t>(k)])], 3);
    for (int k = 0; k < headerSymbols; ++k) {
      const int s = header[static_cast<size_t>(k)];
      bits.put(codeLengthCode[static_cast<size_t>(s)], codeLengthLength[static_cast<size_t>(s)]);
      if (const int e = extraBitsOf(s)) bits.put(headerExtra[static_cast<size_t>(k)], e);
    }
  }
};

}  // namespace

size_t RunDeflater::bound(size_t size) { return size + size / 1024 + 64; }

size_t RunDeflater::compress(const std::uint8_t* in, size_t size, std::uint8_t* out, size_t capacity) {
  if (capacity < bound(size)) throw std::length_error("RunDeflater: the output has less room than bound()");
  out[0] = 0x78, out[1] = 0x01;  // zlib: deflate, 32 KiB window; the fastest level's flag
  BitWriter bits(out + 2);
  symbols_.resize(kBlockSymbols);
  hash_.assign(size_t{1} << kHashBits, 0);
  BlockCodes codes;
  size_t pos = 0;
  do {
    // One block: literal runs and greedy matches, the longest of the distances looked at
    // (a match is taken only where 8 bytes repeat: runs are long, and noise's short
    // repeats would save a bit or two over Huffman-coded literals at a branch each).
    const size_t start = pos;
    std::array<std::uint32_t, kLitLenCodes> litLenFreq{};
    std::array<std::uint32_t, kDistCodes> distFreq{};
    std::array<std::array<std::uint32_t, 256>, 4> literalFreq{};  // four, so that a byte's counts do not wait on each other
    size_t count = 0, literalsFrom = pos;
    std::uint64_t lengthExtraBits = 0;
    auto endLiterals = [&] {
      size_t i = literalsFrom;
      for (; i + 4 <= pos; i += 4)
        ++literalFreq[0][in[i]], ++literalFreq[1][in[i + 1]], ++literalFreq[2][in[i + 2]], ++literalFreq[3][in[i + 3]];
      for (; i < pos; ++i) ++literalFreq[0][in[i]];
      if (pos > literalsFrom) symbols_[count++] = static_cast<std::uint32_t>(pos - literalsFrom);
    };
    // The literals since the last match end; a match of `len` bytes `d` back starts here.
    auto addMatch = [&](std::uint32_t d, size_t len) {
      endLiterals();
      const DistanceCode dc = distanceCode(d);
      symbols_[count++] = kMatch | (d << 9) | static_cast<std::uint32_t>(len);
      ++litLenFreq[kLengthCodes[len].symbol];
      lengthExtraBits += kLengthCodes[len].extraBits + dc.extraBits;
      ++distFreq[dc.code];
      pos += len;
      literalsFrom = pos;
    };
    while (pos < size && count + 4 < kBlockSymbols) {  // room for a match and two literal runs
      if (pos - literalsFrom >= kMaxLiteralRun) endLiterals(), literalsFrom = pos;
      if (pos < kDistances.back() || pos + 8 > size) {  // the first bytes and the last few: literals
        ++pos;
        continue;
      }
      if (pos + 16 <= size) {
        // 8 positions at a time: bit j of run8 says bytes j..j+7 repeat at that distance.
        std::uint32_t any = 0;
        for (size_t k = 0; k < kDistances.size(); ++k) any |= runsOfEight(equalBytes16(in + pos, in + pos - kDistances[k]));
        if ((any & 0xff) == 0) {
          // No run starts here: a repeat from further back? (8 bytes hashed at two of
          // the eight positions, each kept as the latest of its hash; every fourth is
          // enough for long repeats and costs half of every second.)
          size_t found = 0, from = 0;
          for (size_t at = pos; at < pos + 8; at += 4) {
            const std::uint64_t v = load64(in + at);
            std::uint32_t& slot = hash_[static_cast<size_t>((v * 0x9E3779B97F4A7C15ULL) >> (64 - kHashBits))];
            const size_t candidate = slot;
            slot = static_cast<std::uint32_t>(at + 1);
            if (candidate > 0 && at + 1 - candidate <= kWindow && load64(in + candidate - 1) == v) {
              found = at, from = candidate - 1;
              break;
            }
          }
          if (!found) {
            pos += 8;
            continue;
          }
          pos = found;
          addMatch(static_cast<std::uint32_t>(pos - from), commonLength(in + pos, in + from, std::min(kMaxMatch, size - pos)));
          continue;
        }
        pos += static_cast<size_t>(std::countr_zero(any));  // where the first run starts
      }
      size_t best = 0, bestIndex = 0;
      const std::uint64_t here = load64(in + pos);
      const size_t limit = std::min(kMaxMatch, size - pos);
      for (size_t k = 0; k < kDistances.size() && best < limit; ++k)  // (a run of one byte repeats at every distance)
        if (here == load64(in + pos - kDistances[k])) {
          const size_t len = commonLength(in + pos, in + pos - kDistances[k], limit);
          if (len > best) best = len, bestIndex = k;
        }
      if (best < 8) {
        ++pos;
        continue;
      }
      addMatch(static_cast<std::uint32_t>(kDistances[bestIndex]), best);
    }
    endLiterals();
    for (size_t b = 0; b < 256; ++b)
      litLenFreq[b] += literalFreq[0][b] + literalFreq[1][b] + literalFreq[2][b] + literalFreq[3][b];
    const bool last = pos == size;
    ++litLenFreq[kEndOfBlock];
    if (count == 0) ++litLenFreq[0];  // empty input: a code needs two symbols (the 0 is never sent)
    codes.build(litLenFreq, distFreq);
    std::uint64_t dynamicBits = 3 + codes.headerBits + lengthExtraBits;
    for (int s = 0; s < kLitLenCodes; ++s) {
      dynamicBits += static_cast<std::uint64_t>(litLenFreq[static_cast<size_t>(s)]) * codes.litLenLength[static_cast<size_t>(s)];
    }
    for (int d = 0; d < kDistCodes; ++d)
      dynamicBits += static_cast<std::uint64_t>(distFreq[static_cast<size_t>(d)]) * codes.distLength[static_cast<size_t>(d)];
    const size_t span = pos - start;
    const std::uint64_t storedBits = 8 * (span + 5 * ((span + kStoredMax - 1) / kStoredMax)) + 8;
    if (dynamicBits >= storedBits || span == 0) {
      // Stored blocks, each up to 65535 bytes: LEN, its complement, the bytes.
      size_t done = 0;
      do {
        const size_t n = std::min(kStoredMax, span - done);
        bits.put(last && done + n == span ? 1u : 0u, 1);
        bits.put(0, 2);
        bits.alignToByte();
        const std::uint8_t lengths[4] = {static_cast<std::uint8_t>(n), static_cast<std::uint8_t>(n >> 8),
                                         static_cast<std::uint8_t>(~n), static_cast<std::uint8_t>(~n >> 8)};
        bits.bytes(lengths, 4);
        bits.bytes(in + start + done, n);
        done += n;
      } while (done < span);
      continue;
    }
    bits.put(last ? 1u : 0u, 1);
    bits.put(2, 2);  // dynamic Huffman codes
    codes.writeHeader(bits);
    const std::uint8_t* at = in + start;
    for (size_t k = 0; k < count; ++k) {
      const std::uint32_t s = symbols_[k];
      if (!(s & kMatch)) {  // s literals, two to a put
        const std::uint8_t* end = at + s;
        for (; at + 2 <= end; at += 2)
          bits.put(codes.litLenCode[at[0]] | static_cast<std::uint32_t>(codes.litLenCode[at[1]]) << codes.litLenLength[at[0]],
                   codes.litLenLength[at[0]] + codes.litLenLength[at[1]]);
        if (at < end) bits.put(codes.litLenCode[*at], codes.litLenLength[*at]), ++at;
        continue;
      }
      const LengthCode& lc = kLengthCodes[s & 0x1ff];
      bits.put(codes.litLenCode[lc.symbol], codes.litLenLength[lc.symbol]);
      if (lc.extraBits) bits.put(lc.extra, lc.extraBits);
      const DistanceCode dc = distanceCode((s >> 9) & 0xffff);
      bits.put(codes.distCode[dc.code], codes.distLength[dc.code]);
      if (dc.extraBits) bits.put(dc.extra, static_cast<int>(dc.extraBits));
      at += s & 0x1ff;
    }
    bits.put(codes.litLenCode[kEndOfBlock], codes.litLenLength[kEndOfBlock]);
  } while (pos < size);
  bits.alignToByte();
  std::uint8_t* end = bits.end();
  const std::uint32_t adler = adler32Of(in, size);
  for (int k = 3; k >= 0; --k) *end++ = static_cast<std::uint8_t>(adler >> (8 * k));  // big-endian
  return static_cast<size_t>(end - out);
}

}  // namespace spindle
