#pragma once
// A deflate encoder (RFC 1951, in a zlib stream: RFC 1950) for data made of runs: the EXR
// writer's chunks that carry Cryptomatte, whose 24 float channels are a few constant ids
// and coverages per row, and zeros in the ranks no pixel reaches. After EXR's byte split
// and delta predictor a run of one float repeats every 2 bytes and a run of one half
// every byte, so runs are looked for 1, 2 and 4 bytes back, 8 positions at a time with
// word compares; where none starts, 8-byte repeats up to 32 KiB back (the other layer's
// coverage rows, say) through a hash of every fourth position. Matches are extended 8
// bytes at a step and coded with Huffman codes made from each block's own counts.
// On the benchmark's Cryptomatte frames it takes a third of libdeflate's level-4 time
// for files 1.3 times the size (tests/bench/bench_compositing.sh prints both); every
// decoder reads it: plain deflate, blocks of dynamic Huffman codes (or stored blocks,
// where those would not be smaller).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace spindle {

class RunDeflater {
 public:
  /// The most bytes compress() writes for `size` input bytes.
  static size_t bound(size_t size);
  /// `in` as one zlib stream into `out`, which has room for bound(size) bytes; returns
  /// the stream's size. The same input gives the same bytes on every machine.
  size_t compress(const std::uint8_t* in, size_t size, std::uint8_t* out, size_t capacity);

 private:
  std::vector<std::uint32_t> hash_;     // per hash of 8 bytes, the last position seen + 1 (cleared per stream)
  std::vector<std::uint32_t> symbols_;  // one block's literals and matches, kept between calls
};

}  // namespace spindle
