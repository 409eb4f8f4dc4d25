#pragma once
// zlib-format (RFC 1950) compression with libdeflate, which deflates several times faster
// than zlib at the same level: the EXR writer's ZIP/ZIPS chunks. Files differ from
// zlib's bytes but decode to the same data with any inflater.
#include <cstddef>
#include <cstdint>
#include <memory>

struct libdeflate_compressor;

namespace spindle {

class ZlibCompressor {
 public:
  /// `level` as zlib counts it (1 fastest .. 9 smallest; libdeflate goes on to 12).
  explicit ZlibCompressor(int level);
  ~ZlibCompressor();
  ZlibCompressor(const ZlibCompressor&) = delete;
  ZlibCompressor& operator=(const ZlibCompressor&) = delete;

  /// The most bytes compress() can write for `size` input bytes.
  size_t bound(size_t size) const;
  /// Compresses `in` into `out` (room for bound(size) bytes); returns the bytes written.
  size_t compress(const std::uint8_t* in, size_t size, std::uint8_t* out, size_t capacity);

 private:
  libdeflate_compressor* compressor_;
};

/// Adler-32 as a zlib stream ends with it (libdeflate's), of `data` alone.
std::uint32_t adler32Of(const std::uint8_t* data, size_t size);

/// CRC-32 as zlib and PNG compute it (libdeflate's), continuing from `crc` (0 to start).
std::uint32_t crc32Of(std::uint32_t crc, const std::uint8_t* data, size_t size);

}  // namespace spindle
