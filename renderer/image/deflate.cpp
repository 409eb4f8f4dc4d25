// libdeflate behind ZlibCompressor (deflate.h).
#include "image/deflate.h"

#include <libdeflate.h>

#include <new>

namespace spindle {

ZlibCompressor::ZlibCompressor(int level) : compressor_(libdeflate_alloc_compressor(level)) {
  if (!compressor_) throw std::bad_alloc();  // the only way it fails (the level is checked by the loader)
}

ZlibCompressor::~ZlibCompressor() { libdeflate_free_compressor(compressor_); }

size_t ZlibCompressor::bound(size_t size) const { return libdeflate_zlib_compress_bound(compressor_, size); }

size_t ZlibCompressor::compress(const std::uint8_t* in, size_t size, std::uint8_t* out, size_t capacity) {
  return libdeflate_zlib_compress(compressor_, in, size, out, capacity);
}

std::uint32_t adler32Of(const std::uint8_t* data, size_t size) { return libdeflate_adler32(1, data, size); }

std::uint32_t crc32Of(std::uint32_t crc, const std::uint8_t* data, size_t size) { return libdeflate_crc32(crc, data, size); }

}  // namespace spindle
