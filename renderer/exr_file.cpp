// OpenEXR behind writeExr (exr_file.h). Its Core (C) API's pipeline packs each chunk of
// scanlines straight from the framebuffer (half by Imath's rounding, as before), and for
// ZIP/ZIPS the compression step is ours: OpenEXR's byte interleave and delta predictor,
// then libdeflate instead of zlib (several times faster at the same level). Every other
// compression is OpenEXR's own; DWAA/DWAB, which the Core of OpenEXR 3.1 cannot write
// yet, go through its C++ library (Imf) with the same channels and attributes.
#include "exr_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstring>
#include <memory>
#include <vector>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/openexr.h>

#include "deflate.h"
#include "frame_attributes.h"
#include "spindle/error.h"

namespace spindle {

static_assert(std::endian::native == std::endian::little, "EXR chunks are packed little-endian, as the host holds them");

namespace {

/// OpenEXR's default zlib level, which OpenImageIO used too.
constexpr int kDefaultZipLevel = 4;

/// The last message OpenEXR reported on this thread (its error callback has no user data
/// before the context exists).
thread_local std::string lastExrError;

void recordError(exr_const_context_t, exr_result_t, const char* message) { lastExrError = message ? message : ""; }

/// Where a file channel's values come from: every `stride`-th float from `data`.
struct ChannelSource {
  const char* name;
  exr_pixel_type_t type;
  const float* data;
  int stride;
};

struct Job {
  std::vector<ChannelSource> sources;  // in the file's channel order
  int width = 0;
  std::unique_ptr<ZlibCompressor> zlib;  // ZIP and ZIPS only
  std::vector<std::uint8_t> scratch, compressed;
  int fd = -1;
  std::string ioError;
};

void check(exr_result_t rv, const char* what) {
  if (rv == EXR_ERR_SUCCESS) return;
  const std::string detail = lastExrError.empty() ? exr_get_default_error_message(rv) : lastExrError;
  throw RenderError(std::string(what) + ": " + detail);
}

int64_t writeToFd(exr_const_context_t, void* userData, const void* buffer, uint64_t size, uint64_t offset,
                  exr_stream_error_func_ptr_t) {
  Job& job = *static_cast<Job*>(userData);
  const auto* p = static_cast<const char*>(buffer);
  uint64_t done = 0;
  while (done < size) {
    const ssize_t n = ::pwrite(job.fd, p + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      job.ioError = std::strerror(n < 0 ? errno : ENOSPC);
      return -1;
    }
    done += static_cast<uint64_t>(n);
  }
  return static_cast<int64_t>(size);
}

/// Scanlines of the chunk, channel after channel in the file's order, as EXR stores them.
exr_result_t packChunk(exr_encode_pipeline_t* e) {
  const Job& job = *static_cast<const Job*>(e->encoding_user_data);
  auto* out = static_cast<std::uint8_t*>(e->packed_buffer);
  const int w = e->chunk.width;
  for (int y = e->chunk.start_y; y < e->chunk.start_y + e->chunk.height; ++y) {
    const size_t row = static_cast<size_t>(y) * static_cast<size_t>(job.width);
    for (const ChannelSource& src : job.sources) {
      const float* in = src.data + row * static_cast<size_t>(src.stride);
      if (src.type == EXR_PIXEL_HALF) {
        for (int x = 0; x < w; ++x, out += 2) {
          const std::uint16_t h = imath_float_to_half(in[static_cast<size_t>(x) * static_cast<size_t>(src.stride)]);
          std::memcpy(out, &h, 2);
        }
      } else {
        for (int x = 0; x < w; ++x, out += 4) std::memcpy(out, &in[static_cast<size_t>(x) * static_cast<size_t>(src.stride)], 4);
      }
    }
  }
  e->packed_bytes = static_cast<uint64_t>(out - static_cast<std::uint8_t*>(e->packed_buffer));
  return EXR_ERR_SUCCESS;
}

/// ZIP/ZIPS as OpenEXR encodes them: bytes split into even and odd halves, each byte
/// replaced by its difference to the previous one (+128), then a zlib stream; a chunk
/// that would not shrink is stored as it is.
exr_result_t zipChunk(exr_encode_pipeline_t* e) {
  Job& job = *static_cast<Job*>(e->encoding_user_data);
  const size_t n = e->packed_bytes;
  const auto* raw = static_cast<const std::uint8_t*>(e->packed_buffer);
  job.scratch.resize(n);
  std::uint8_t* t = job.scratch.data();
  const size_t half = (n + 1) / 2;
  for (size_t i = 0; i < half; ++i) t[i] = raw[2 * i];
  for (size_t i = 0; i + half < n; ++i) t[half + i] = raw[2 * i + 1];
  for (size_t i = n - 1; i > 0; --i) t[i] = static_cast<std::uint8_t>(t[i] - t[i - 1] + 128);
  job.compressed.resize(job.zlib->bound(n));
  size_t size = job.zlib->compress(t, n, job.compressed.data(), job.compressed.size());
  // A chunk as large as its data reads back as uncompressed: store it so.
  if (size == 0 || size >= n) {
    std::memcpy(job.compressed.data(), raw, n);
    size = n;
  }
  e->compressed_buffer = job.compressed.data();
  e->compressed_bytes = size;
  e->compressed_alloc_size = 0;  // ours: OpenEXR frees only what it allocated
  return EXR_ERR_SUCCESS;
}

exr_compression_t compressionOf(const std::string& name) {
  static const std::pair<const char*, exr_compression_t> kinds[] = {
      {"none", EXR_COMPRESSION_NONE}, {"rle", EXR_COMPRESSION_RLE},     {"zips", EXR_COMPRESSION_ZIPS},
      {"zip", EXR_COMPRESSION_ZIP},   {"piz", EXR_COMPRESSION_PIZ},     {"pxr24", EXR_COMPRESSION_PXR24},
      {"b44", EXR_COMPRESSION_B44},   {"b44a", EXR_COMPRESSION_B44A},   {"dwaa", EXR_COMPRESSION_DWAA},
      {"dwab", EXR_COMPRESSION_DWAB}};
  for (const auto& [n, c] : kinds)
    if (name == n) return c;
  throw RenderError("unknown EXR compression '" + name + "'");
}

/// DWAA/DWAB through Imf. Its writer takes each channel in the file's own type: half
/// channels are converted first, with the same Imath rounding; float ones are read in place.
void writeExrWithImf(const std::string& path, const Framebuffer& fb, const std::vector<ChannelSource>& channels,
                     exr_compression_t compression, const FrameMetadata& meta) {
  Imf::Header header(fb.width, fb.height);
  header.compression() = compression == EXR_COMPRESSION_DWAA ? Imf::DWAA_COMPRESSION : Imf::DWAB_COMPRESSION;
  header.dwaCompressionLevel() = 45.0f;
  header.insert("dwaCompressionLevel", Imf::FloatAttribute(45.0f));  // as OpenImageIO wrote it
  header.insert("capDate", Imf::StringAttribute(kFixedDateTime));
  for (const FrameAttribute& a : frameAttributes(meta)) {
    if (a.kind == FrameAttribute::Kind::Int) header.insert(a.name, Imf::IntAttribute(a.intValue));
    else if (a.kind == FrameAttribute::Kind::Float) header.insert(a.name, Imf::FloatAttribute(a.floatValue));
    else header.insert(a.name, Imf::StringAttribute(a.text));
  }
  Imf::FrameBuffer slices;
  std::vector<std::vector<half>> halves;
  halves.reserve(channels.size());
  const size_t n = fb.pixelCount(), w = static_cast<size_t>(fb.width);
  for (const ChannelSource& c : channels) {
    if (c.type == EXR_PIXEL_HALF) {
      header.channels().insert(c.name, Imf::Channel(Imf::HALF));
      std::vector<half>& h = halves.emplace_back(n);
      for (size_t i = 0; i < n; ++i) h[i] = half(c.data[i * static_cast<size_t>(c.stride)]);
      slices.insert(c.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(h.data()), sizeof(half), sizeof(half) * w));
    } else {
      header.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
      const size_t xStride = sizeof(float) * static_cast<size_t>(c.stride);
      slices.insert(c.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(c.data)), xStride, xStride * w));
    }
  }
  try {
    Imf::OutputFile out(path.c_str(), header, 1);
    out.setFrameBuffer(slices);
    out.writePixels(fb.height);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw RenderError(e.what());
  }
}

/// Closes the context (and with it the file's chunk table) however the write ends.
struct ContextGuard {
  exr_context_t ctx = nullptr;
  ~ContextGuard() {
    if (ctx) exr_finish(&ctx);
  }
};

}  // namespace

void writeExr(const std::string& path, const Framebuffer& fb, const RenderSettings& settings, const FrameMetadata& meta) {
  const exr_pixel_type_t colour = settings.exrPixelType == ExrPixelType::Float ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
  // Z and id always float: half cannot hold large depths or ids exactly.
  std::vector<ChannelSource> channels = {{"R", colour, fb.rgba.data() + 0, 4},
                                         {"G", colour, fb.rgba.data() + 1, 4},
                                         {"B", colour, fb.rgba.data() + 2, 4},
                                         {"A", colour, fb.rgba.data() + 3, 4}};
  if (!fb.depth.empty()) channels.push_back({"Z", EXR_PIXEL_FLOAT, fb.depth.data(), 1});
  if (!fb.normal.empty())
    for (int k = 0; k < 3; ++k) channels.push_back({k == 0 ? "N.x" : k == 1 ? "N.y" : "N.z", colour, fb.normal.data() + k, 3});
  if (!fb.albedo.empty())
    for (int k = 0; k < 3; ++k)
      channels.push_back({k == 0 ? "albedo.R" : k == 1 ? "albedo.G" : "albedo.B", colour, fb.albedo.data() + k, 3});
  if (!fb.id.empty()) channels.push_back({"id", EXR_PIXEL_FLOAT, fb.id.data(), 1});

  const exr_compression_t compression = compressionOf(settings.exrCompression);
  if (compression == EXR_COMPRESSION_DWAA || compression == EXR_COMPRESSION_DWAB)
    return writeExrWithImf(path, fb, channels, compression, meta);
  Job job;
  job.width = fb.width;
  job.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (job.fd < 0) throw RenderError(std::string("cannot open for writing: ") + std::strerror(errno));
  struct FdGuard {
    int& fd;
    ~FdGuard() {
      if (fd >= 0) ::close(fd);
    }
  } fdGuard{job.fd};

  lastExrError.clear();
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = &recordError;
  init.user_data = &job;
  init.write_fn = &writeToFd;
  ContextGuard guard;
  check(exr_start_write(&guard.ctx, path.c_str(), EXR_WRITE_FILE_DIRECTLY, &init), "cannot start the EXR file");
  exr_context_t ctx = guard.ctx;
  int part = 0;
  check(exr_add_part(ctx, nullptr, EXR_STORAGE_SCANLINE, &part), "cannot add the EXR part");
  check(exr_initialize_required_attr_simple(ctx, part, fb.width, fb.height, compression), "cannot set the EXR header");
  for (const ChannelSource& c : channels)
    check(exr_add_channel(ctx, part, c.name, c.type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1), "cannot add an EXR channel");
  check(exr_attr_set_string(ctx, part, "capDate", kFixedDateTime), "cannot set capDate");
  for (const FrameAttribute& a : frameAttributes(meta)) {
    const char* n = a.name.c_str();
    const exr_result_t rv = a.kind == FrameAttribute::Kind::Int     ? exr_attr_set_int(ctx, part, n, a.intValue)
                            : a.kind == FrameAttribute::Kind::Float ? exr_attr_set_float(ctx, part, n, a.floatValue)
                                                                    : exr_attr_set_string(ctx, part, n, a.text.c_str());
    check(rv, "cannot set an EXR attribute");
  }

  // The pipeline meets the channels in the file's (sorted) order: line the sources up.
  const exr_attr_chlist_t* fileChannels = nullptr;
  check(exr_get_channels(ctx, part, &fileChannels), "cannot list the EXR channels");
  for (int i = 0; i < fileChannels->num_channels; ++i)
    for (const ChannelSource& c : channels)
      if (std::strcmp(c.name, fileChannels->entries[i].name.str) == 0) job.sources.push_back(c);
  if (compression == EXR_COMPRESSION_ZIP || compression == EXR_COMPRESSION_ZIPS)
    job.zlib = std::make_unique<ZlibCompressor>(settings.exrZipLevel > 0 ? settings.exrZipLevel : kDefaultZipLevel);

  check(exr_write_header(ctx), "cannot write the EXR header");
  int chunks = 0, linesPerChunk = 0;
  check(exr_get_chunk_count(ctx, part, &chunks), "cannot count the EXR chunks");
  check(exr_get_scanlines_per_chunk(ctx, part, &linesPerChunk), "cannot size the EXR chunks");
  exr_encode_pipeline_t encode = {};
  struct PipelineGuard {
    exr_context_t ctx;
    exr_encode_pipeline_t& e;
    bool live = false;
    ~PipelineGuard() {
      if (live) exr_encoding_destroy(ctx, &e);
    }
  } pipelineGuard{ctx, encode};
  for (int c = 0; c < chunks; ++c) {
    exr_chunk_info_t chunk;
    check(exr_write_scanline_chunk_info(ctx, part, c * linesPerChunk, &chunk), "cannot lay out an EXR chunk");
    if (!pipelineGuard.live) {
      check(exr_encoding_initialize(ctx, part, &chunk, &encode), "cannot start the EXR encoder");
      pipelineGuard.live = true;
    } else {
      check(exr_encoding_update(ctx, part, &chunk, &encode), "cannot encode an EXR chunk");
    }
    // packChunk reads the framebuffer itself; the pipeline only checks that each
    // channel names a source and an element size.
    for (int k = 0; k < encode.channel_count; ++k) {
      exr_coding_channel_info_t& ch = encode.channels[k];
      ch.encode_from_ptr = reinterpret_cast<const std::uint8_t*>(job.sources[static_cast<size_t>(k)].data);
      ch.user_bytes_per_element = ch.bytes_per_element;
      ch.user_data_type = ch.data_type;
      ch.user_pixel_stride = ch.bytes_per_element;
      ch.user_line_stride = ch.bytes_per_element * ch.width;
    }
    if (c == 0) {
      check(exr_encoding_choose_default_routines(ctx, part, &encode), "cannot set up the EXR encoder");
      encode.convert_and_pack_fn = &packChunk;
      if (job.zlib) encode.compress_fn = &zipChunk;
      encode.encoding_user_data = &job;
    }
    const exr_result_t rv = exr_encoding_run(ctx, part, &encode);
    if (!job.ioError.empty()) throw RenderError("cannot write: " + job.ioError);
    check(rv, "cannot encode an EXR chunk");
  }
  if (encode.compressed_buffer == job.compressed.data()) encode.compressed_buffer = nullptr;
  pipelineGuard.live = false;
  check(exr_encoding_destroy(ctx, &encode), "cannot finish the EXR encoder");
  guard.ctx = nullptr;
  const exr_result_t finished = exr_finish(&ctx);
  if (!job.ioError.empty()) throw RenderError("cannot write: " + job.ioError);
  check(finished, "cannot finish the EXR file");
  const int fd = job.fd;
  job.fd = -1;
  if (::close(fd) != 0) throw RenderError(std::string("cannot write: ") + std::strerror(errno));
}

}  // namespace spindle
