// OpenEXR behind writeExr (exr_file.h), through its Core (C) API. Chunks of scanlines
// are packed straight from the framebuffer (half by Imath's rounding, F16C where the CPU
// has it: half_float.h). For ZIP/ZIPS the compression is ours: OpenEXR's byte interleave
// and delta predictor, then libdeflate instead of zlib (1.8x faster at the same level),
// chunks in parallel; every other compression is OpenEXR's own, through its pipeline.
// DWAA/DWAB, which the Core of OpenEXR 3.1 cannot write yet, go through its C++ library
// in the DWA module (exr_dwa.cpp), loaded on demand.
#include "image/exr_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <memory>
#include <vector>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <OpenEXR/openexr.h>

#include "image/deflate.h"
#include "image/exr_dwa_module.h"
#include "image/frame_attributes.h"
#include "image/half_float.h"
#include "image/run_deflate.h"
#include "spindle/error.h"

namespace spindle {

static_assert(std::endian::native == std::endian::little, "EXR chunks are packed little-endian, as the host holds them");

namespace {

constexpr const char* kRgba[] = {"R", "G", "B", "A"};

/// OpenEXR's default zlib level, which OpenImageIO used too.
constexpr int kDefaultZipLevel = 4;

/// The last message OpenEXR reported on this thread (its error callback has no user data
/// before the context exists).
thread_local std::string lastExrError;

void recordError(exr_const_context_t, exr_result_t, const char* message) { lastExrError = message ? message : ""; }

/// Where a file channel's values come from: float `offset` of each pixel's `components`
/// in `buffer`; or, for a Cryptomatte channel, of rank `rank`'s pairs in `crypto`, looked
/// up as its rows are packed (a rank is made when the film first reaches it; until then,
/// and in a rank no pixel reached, zeros).
struct ChannelSource {
  const char* name;
  exr_pixel_type_t type;
  const float* buffer;
  int components, offset;
  const CryptomattePlanes* crypto = nullptr;
  int rank = 0;
};

/// The file being written, and the first write error.
struct FileSink {
  int fd = -1;
  std::string ioError;  // the system's words for a failed write, and its number
  int ioErrno = 0;
  void rethrow() const {
    if (!ioError.empty()) throw IoError(ioError, ioErrno);
  }
};

/// One part of the file: its channels' sources.
struct Job {
  std::vector<ChannelSource> sources;  // in the file's channel order
  int width = 0;
  bool cryptomatte = false;  // it carries Cryptomatte's channels (run_deflate.h)
  FileSink* sink = nullptr;
  std::vector<std::uint16_t> halves;  // packChunk's scratch
};

void check(exr_result_t rv, const char* what) {
  if (rv == EXR_ERR_SUCCESS) return;
  const std::string detail = lastExrError.empty() ? exr_get_default_error_message(rv) : lastExrError;
  throw RenderError(std::string(what) + ": " + detail);
}

int64_t writeToFd(exr_const_context_t, void* userData, const void* buffer, uint64_t size, uint64_t offset,
                  exr_stream_error_func_ptr_t) {
  FileSink& sink = *static_cast<FileSink*>(userData);
  const auto* p = static_cast<const char*>(buffer);
  uint64_t done = 0;
  while (done < size) {
    const ssize_t n = ::pwrite(sink.fd, p + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      sink.ioErrno = n < 0 ? errno : ENOSPC;
      sink.ioError = std::strerror(sink.ioErrno);
      return -1;
    }
    done += static_cast<uint64_t>(n);
  }
  return static_cast<int64_t>(size);
}

/// Scanlines [y0, y0 + lines), channel after channel in the file's order, as EXR stores
/// them; returns the bytes written to `out`. Half channels come from one conversion of
/// each buffer's row (`halves`: scratch).
size_t packRows(const Job& job, int y0, int lines, std::uint8_t* out, std::vector<std::uint16_t>& halves) {
  std::uint8_t* const start = out;
  const auto w = static_cast<size_t>(job.width);
  halves.resize(4 * w);
  for (int y = y0; y < y0 + lines; ++y) {
    const float* converted = nullptr;  // the buffer whose row `halves` holds
    for (const ChannelSource& src : job.sources) {
      const auto n = static_cast<size_t>(src.components);
      const size_t rowStart = static_cast<size_t>(y) * w * n;
      if (src.type == EXR_PIXEL_HALF) {
        const float* row = src.buffer + rowStart;
        if (converted != src.buffer) {
          floatsToHalves(row, w * n, halves.data());
          converted = src.buffer;
        }
        const std::uint16_t* h = halves.data() + src.offset;
        for (size_t x = 0; x < w; ++x, out += 2) std::memcpy(out, &h[x * n], 2);
      } else if (!src.crypto) {
        const float* in = src.buffer + rowStart + static_cast<size_t>(src.offset);
        for (size_t x = 0; x < w; ++x, out += 4) std::memcpy(out, &in[x * n], 4);
      } else if (const float* pairs = src.crypto->find(src.rank)) {
        const float* in = pairs + rowStart + static_cast<size_t>(src.offset);
        for (size_t x = 0; x < w; ++x, out += 4) std::memcpy(out, &in[2 * x], 4);
      } else {
        std::memset(out, 0, 4 * w);
        out += 4 * w;
      }
    }
  }
  return static_cast<size_t>(out - start);
}

size_t bytesPerRow(const Job& job) {
  size_t n = 0;
  for (const ChannelSource& src : job.sources) n += static_cast<size_t>(job.width) * (src.type == EXR_PIXEL_HALF ? 2 : 4);
  return n;
}

/// The pipeline's packing step, for the compressions OpenEXR performs.
exr_result_t packChunk(exr_encode_pipeline_t* e) {
  Job& job = *static_cast<Job*>(e->encoding_user_data);
  e->packed_bytes =
      packRows(job, e->chunk.start_y, e->chunk.height, static_cast<std::uint8_t*>(e->packed_buffer), job.halves);
  return EXR_ERR_SUCCESS;
}

/// One ZIP/ZIPS chunk as OpenEXR encodes it: the bytes split into even and odd halves,
/// each byte replaced by its difference to the one before (+128), then a zlib stream;
/// a chunk that would not shrink is stored as it is (a reader takes a chunk of the
/// unpacked size as uncompressed).
/// At the default level (`level` 0) a chunk with Cryptomatte's channels, nearly all
/// runs, goes through RunDeflater: a third of libdeflate's time there, for files about
/// 1.3 times the size; a level the scene sets is libdeflate's at that level.
struct ZipChunkEncoder {
  int level;
  ZlibCompressor zlib;
  RunDeflater runs;
  // A Cryptomatte frame's chunk is a megabyte: its rooms come in huge pages, and go
  // back to the planes kept for the next frame (pixel_plane.h), as a frame's planes do.
  std::vector<std::uint8_t, PixelAllocator<std::uint8_t>> packed, predicted, deflated;
  std::vector<std::uint16_t> halves;
  explicit ZipChunkEncoder(int zlibLevel) : level(zlibLevel), zlib(zlibLevel > 0 ? zlibLevel : kDefaultZipLevel) {}

  void encode(const Job& job, int y0, int lines, std::vector<std::uint8_t>& out) {
    packed.resize(bytesPerRow(job) * static_cast<size_t>(lines));
    const size_t n = packRows(job, y0, lines, packed.data(), halves);
    predicted.resize(n);
    const std::uint8_t* raw = packed.data();
    std::uint8_t* t = predicted.data();
    // t = even bytes then odd bytes; t[i] - t[i - 1] + 128, with t[0] as it is.
    const size_t half = (n + 1) / 2;
    t[0] = raw[0];
    for (size_t i = 1; i < half; ++i) t[i] = static_cast<std::uint8_t>(raw[2 * i] - raw[2 * i - 2] + 128);
    if (half < n) t[half] = static_cast<std::uint8_t>(raw[1] - raw[2 * half - 2] + 128);
    for (size_t j = 1; half + j < n; ++j) t[half + j] = static_cast<std::uint8_t>(raw[2 * j + 1] - raw[2 * j - 1] + 128);
    // Deflated into the thread's own room, then only the stream's bytes to `out`: a
    // chunk's room is the size of its raw bytes (1 MB with Cryptomatte), and giving each
    // chunk of a frame one would zero, and on a first frame fault in, 24 MB.
    const bool byRuns = level == 0 && job.cryptomatte;
    const size_t room = byRuns ? RunDeflater::bound(n) : zlib.bound(n);
    if (deflated.size() < room) deflated.resize(room);
    const size_t size = byRuns ? runs.compress(t, n, deflated.data(), room) : zlib.compress(t, n, deflated.data(), room);
    if (size == 0 || size >= n) out.assign(raw, raw + n);
    else out.assign(deflated.data(), deflated.data() + size);
  }
};

/// ZIP/ZIPS: while the frame renders, each chunk is encoded on this thread as soon as its
/// rows are final; once every row is, the chunks left are deflated in parallel on up to
/// `threads` threads, a batch at a time (bounded memory for large frames). Chunks are
/// written in order.
void writeZipChunks(exr_context_t ctx, int part, const Job& job, int height, int linesPerChunk, int chunks, int level,
                    int threads, RowProgress* rows) {
  constexpr int kBatch = 64;
  // One encoder per thread, kept for the next frame by the threads that outlive it (TBB's
  // workers): a compressor's tables are 0.5 MB. The frame writer's own thread is new each
  // frame (sequence_run.cpp), so its encoder is made again, from freed heap memory (one
  // arena: support/process_heap.h), not from fresh pages.
  auto encoder = [level]() -> ZipChunkEncoder& {
    thread_local std::unique_ptr<ZipChunkEncoder> mine;
    if (!mine || mine->level != level) mine = std::make_unique<ZipChunkEncoder>(level);
    return *mine;
  };
  auto write = [&](int c, const std::vector<std::uint8_t>& data) {
    const exr_result_t rv = exr_write_scanline_chunk(ctx, part, c * linesPerChunk, data.data(), data.size());
    job.sink->rethrow();
    check(rv, "cannot write an EXR chunk");
  };
  auto linesOf = [&](int c) { return std::min(linesPerChunk, height - c * linesPerChunk); };
  int c = 0;
  std::vector<std::uint8_t> one;
  while (c < chunks && rows && rows->ready() < height) {
    waitForRows(rows, c * linesPerChunk + linesOf(c));
    encoder().encode(job, c * linesPerChunk, linesOf(c), one);
    write(c++, one);
  }
  tbb::task_arena arena(std::max(1, threads));
  std::vector<std::vector<std::uint8_t>> encoded(static_cast<size_t>(std::min(chunks, kBatch)));
  for (int first = c; first < chunks; first += kBatch) {
    const int last = std::min(chunks, first + kBatch);
    arena.execute([&] {
      tbb::parallel_for(first, last, [&](int k) {
        encoder().encode(job, k * linesPerChunk, linesOf(k), encoded[static_cast<size_t>(k - first)]);
      });
    });
    for (int k = first; k < last; ++k) write(k, encoded[static_cast<size_t>(k - first)]);
  }
}

/// Every other compression: OpenEXR's own, chunk after chunk through its pipeline, which
/// packs with packChunk.
void writePipelineChunks(exr_context_t ctx, int part, Job& job, int height, int chunks, int linesPerChunk, RowProgress* rows) {
  exr_encode_pipeline_t encode = {};
  struct PipelineGuard {
    exr_context_t ctx;
    exr_encode_pipeline_t& e;
    bool live = false;
    ~PipelineGuard() {
      if (live) exr_encoding_destroy(ctx, &e);
    }
  } guard{ctx, encode};
  for (int c = 0; c < chunks; ++c) {
    waitForRows(rows, std::min(height, (c + 1) * linesPerChunk));
    exr_chunk_info_t chunk;
    check(exr_write_scanline_chunk_info(ctx, part, c * linesPerChunk, &chunk), "cannot lay out an EXR chunk");
    if (!guard.live) {
      check(exr_encoding_initialize(ctx, part, &chunk, &encode), "cannot start the EXR encoder");
      guard.live = true;
    } else {
      check(exr_encoding_update(ctx, part, &chunk, &encode), "cannot encode an EXR chunk");
    }
    // packChunk reads the framebuffer itself; the pipeline only checks that each
    // channel names a source (not null: a Cryptomatte channel names its planes) and an
    // element size.
    for (int k = 0; k < encode.channel_count; ++k) {
      exr_coding_channel_info_t& ch = encode.channels[k];
      const ChannelSource& src = job.sources[static_cast<size_t>(k)];
      ch.encode_from_ptr = src.crypto ? reinterpret_cast<const std::uint8_t*>(src.crypto) : reinterpret_cast<const std::uint8_t*>(src.buffer);
      ch.user_bytes_per_element = ch.bytes_per_element;
      ch.user_data_type = ch.data_type;
      ch.user_pixel_stride = ch.bytes_per_element;
      ch.user_line_stride = ch.bytes_per_element * ch.width;
    }
    if (c == 0) {
      check(exr_encoding_choose_default_routines(ctx, part, &encode), "cannot set up the EXR encoder");
      encode.convert_and_pack_fn = &packChunk;
      encode.encoding_user_data = &job;
    }
    const exr_result_t rv = exr_encoding_run(ctx, part, &encode);
    job.sink->rethrow();
    check(rv, "cannot encode an EXR chunk");
  }
  guard.live = false;
  check(exr_encoding_destroy(ctx, &encode), "cannot finish the EXR encoder");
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

/// Closes the context (and with it the file's chunk table) however the write ends.
struct ContextGuard {
  exr_context_t ctx = nullptr;
  ~ContextGuard() {
    if (ctx) exr_finish(&ctx);
  }
};

}  // namespace

namespace {

/// A part of the file as planned: its name (null: a single-part file), compression, and
/// channels.
struct PartPlan {
  const char* name;
  exr_compression_t compression;
  int zipLevel;  // 0: the default (ZipChunkEncoder)
  std::vector<ChannelSource> channels;
  bool cryptomatte = false;
};

bool isDwa(exr_compression_t c) { return c == EXR_COMPRESSION_DWAA || c == EXR_COMPRESSION_DWAB; }

}  // namespace

void writeExr(const std::string& path, const Framebuffer& fb, const RenderSettings& settings, const FrameMetadata& meta,
              int threads, RowProgress* rows) {
  const exr_pixel_type_t colour = settings.exrPixelType == ExrPixelType::Float ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
  // The passes' channels as the table says (passes.h): Z and id, say, always float, as
  // half cannot hold large depths or ids exactly.
  std::vector<ChannelSource> beauty, data;
  for (int k = 0; k < 4; ++k) beauty.push_back({kRgba[k], colour, fb.rgba.data(), 4, k});
  for (const PassInfo& info : kPasses) {
    const PixelPlane& plane = fb.pass(info.pass);
    if (plane.empty()) continue;
    const exr_pixel_type_t type = info.pixelType == PassPixelType::Colour ? colour : EXR_PIXEL_FLOAT;
    for (int k = 0; k < info.components; ++k)
      data.push_back({info.channels[static_cast<size_t>(k)].data(), type, plane.data(), info.components, k});
  }
  // Cryptomatte: <layer>00.R G B A = rank 0's id and coverage, rank 1's, ...; always float.
  std::vector<std::string> cryptoNames;
  for (CryptomatteKind kind : {CryptomatteKind::Object, CryptomatteKind::Material})
    if (!fb.crypto(kind).empty())
      for (int r = 0; r < 2 * fb.crypto(kind).ranks(); ++r) {
        char set[16];
        std::snprintf(set, sizeof set, "%02d.", r / 4);
        cryptoNames.push_back(std::string(cryptomatteLayerName(kind)) + set + kRgba[r % 4]);
      }
  for (size_t k = 0, c = 0; k < static_cast<size_t>(kCryptomatteKinds); ++k) {
    const CryptomattePlanes& planes = fb.cryptomatte[k];
    if (planes.empty()) continue;
    for (int r = 0; r < 2 * planes.ranks(); ++r, ++c)
      data.push_back({cryptoNames[c].c_str(), EXR_PIXEL_FLOAT, nullptr, 2, r % 2, &planes, r / 2});
  }

  // One part, or (render.exr.parts) the colour at its compression and the data in ZIP.
  const exr_compression_t compression = compressionOf(settings.exrCompression);
  const int zipLevel = settings.exrZipLevel;
  const bool cryptomatte = !cryptoNames.empty();
  std::vector<PartPlan> parts;
  if (settings.exrMultiPart() && !data.empty()) {
    parts.push_back({"rgba", compression, zipLevel, beauty});
    parts.push_back({"data", EXR_COMPRESSION_ZIP, zipLevel, data, cryptomatte});
  } else {
    parts.push_back({nullptr, compression, zipLevel, beauty, cryptomatte});
    parts.back().channels.insert(parts.back().channels.end(), data.begin(), data.end());
  }

  if (isDwa(compression)) {
    const exr_dwa_module::Api& dwa = exr_dwa_module::get();
    waitForRows(rows, fb.height);
    PixelPlane zeros;  // the pairs of a Cryptomatte rank no pixel reached
    std::vector<exr_dwa_module::Channel> list;
    for (size_t p = 0; p < parts.size(); ++p)
      for (const ChannelSource& c : parts[p].channels) {
        const float* buffer = c.crypto ? c.crypto->find(c.rank) : c.buffer;
        if (!buffer) {
          if (zeros.empty()) zeros.assign(2 * fb.pixelCount(), 0.0f);
          buffer = zeros.data();
        }
        list.push_back({c.name, c.type == EXR_PIXEL_HALF, buffer, c.components, c.offset, static_cast<int>(p)});
      }
    modules::rethrow(dwa.write(path, fb, list.data(), static_cast<int>(list.size()), compression == EXR_COMPRESSION_DWAB, meta));
    return;
  }
  FileSink sink;
  sink.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (sink.fd < 0) throw IoError(std::string("cannot open for writing: ") + std::strerror(errno), errno);
  struct FdGuard {
    int& fd;
    ~FdGuard() {
      if (fd >= 0) ::close(fd);
    }
  } fdGuard{sink.fd};

  lastExrError.clear();
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = &recordError;
  init.user_data = &sink;
  init.write_fn = &writeToFd;
  ContextGuard guard;
  check(exr_start_write(&guard.ctx, path.c_str(), EXR_WRITE_FILE_DIRECTLY, &init), "cannot start the EXR file");
  exr_context_t ctx = guard.ctx;
  const std::vector<FrameAttribute> attributes = exrAttributes(meta);
  std::vector<Job> jobs(parts.size());
  for (size_t p = 0; p < parts.size(); ++p) {
    int part = 0;
    check(exr_add_part(ctx, parts[p].name, EXR_STORAGE_SCANLINE, &part), "cannot add the EXR part");
    check(exr_initialize_required_attr_simple(ctx, part, fb.width, fb.height, parts[p].compression), "cannot set the EXR header");
    for (const ChannelSource& c : parts[p].channels)
      check(exr_add_channel(ctx, part, c.name, c.type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1), "cannot add an EXR channel");
    // Every part carries the frame's attributes: a reader of either part learns them.
    for (const FrameAttribute& a : attributes) {
      const char* n = a.name.c_str();
      exr_result_t rv = EXR_ERR_SUCCESS;
      switch (a.kind) {
        case FrameAttribute::Kind::Int: rv = exr_attr_set_int(ctx, part, n, a.intValue); break;
        case FrameAttribute::Kind::Float: rv = exr_attr_set_float(ctx, part, n, a.floatValue); break;
        case FrameAttribute::Kind::String: rv = exr_attr_set_string(ctx, part, n, a.text.c_str()); break;
        case FrameAttribute::Kind::M44f: {
          exr_attr_m44f_t m;
          std::copy(a.floats.begin(), a.floats.end(), m.m);
          rv = exr_attr_set_m44f(ctx, part, n, &m);
          break;
        }
        case FrameAttribute::Kind::V2f: {
          exr_attr_v2f_t v;
          v.arr[0] = a.floats[0], v.arr[1] = a.floats[1];
          rv = exr_attr_set_v2f(ctx, part, n, &v);
          break;
        }
        case FrameAttribute::Kind::Chromaticities: {
          const std::array<float, 16>& f = a.floats;
          const exr_attr_chromaticities_t c = {f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]};
          rv = exr_attr_set_chromaticities(ctx, part, n, &c);
          break;
        }
        case FrameAttribute::Kind::Rational: {
          const exr_attr_rational_t r = {a.intValue, a.denominator};
          rv = exr_attr_set_rational(ctx, part, n, &r);
          break;
        }
      }
      if (rv != EXR_ERR_SUCCESS) check(rv, ("cannot set the EXR attribute " + a.name).c_str());
    }
    // Chunks hold the channels in the file's (sorted) order: line the sources up.
    const exr_attr_chlist_t* fileChannels = nullptr;
    check(exr_get_channels(ctx, part, &fileChannels), "cannot list the EXR channels");
    Job& job = jobs[p];
    job.width = fb.width;
    job.cryptomatte = parts[p].cryptomatte;
    job.sink = &sink;
    for (int i = 0; i < fileChannels->num_channels; ++i)
      for (const ChannelSource& c : parts[p].channels)
        if (std::strcmp(c.name, fileChannels->entries[i].name.str) == 0) job.sources.push_back(c);
  }
  const exr_result_t header = exr_write_header(ctx);
  sink.rethrow();  // a full disk is told as such
  check(header, "cannot write the EXR header");
  // Part after part: the first streams while the frame renders, the rest follow.
  for (size_t p = 0; p < parts.size(); ++p) {
    const int part = static_cast<int>(p);
    int chunks = 0, linesPerChunk = 0;
    check(exr_get_chunk_count(ctx, part, &chunks), "cannot count the EXR chunks");
    check(exr_get_scanlines_per_chunk(ctx, part, &linesPerChunk), "cannot size the EXR chunks");
    if (parts[p].compression == EXR_COMPRESSION_ZIP || parts[p].compression == EXR_COMPRESSION_ZIPS)
      writeZipChunks(ctx, part, jobs[p], fb.height, linesPerChunk, chunks, parts[p].zipLevel, threads, rows);
    else
      writePipelineChunks(ctx, part, jobs[p], fb.height, chunks, linesPerChunk, rows);
  }
  guard.ctx = nullptr;
  const exr_result_t finished = exr_finish(&ctx);
  sink.rethrow();
  check(finished, "cannot finish the EXR file");
  const int fd = sink.fd;
  sink.fd = -1;
  if (::close(fd) != 0) throw IoError(std::strerror(errno), errno);
}

FrameFileHeader inspectExr(const std::string& path) {
  FrameFileHeader out;
  struct stat st = {};
  if (::stat(path.c_str(), &st) != 0) {
    out.damage = std::string("cannot read it: ") + std::strerror(errno);
    return out;
  }
  const auto fileSize = static_cast<std::uint64_t>(st.st_size);
  if (fileSize == 0) {
    out.damage = "empty (0 bytes)";
    return out;
  }
  lastExrError.clear();
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = &recordError;
  init.flags |= EXR_CONTEXT_FLAG_SILENT_HEADER_PARSE | EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
  ContextGuard guard;
  const exr_result_t opened = exr_start_read(&guard.ctx, path.c_str(), &init);
  auto why = [](exr_result_t rv) { return lastExrError.empty() ? std::string(exr_get_default_error_message(rv)) : lastExrError; };
  if (opened != EXR_ERR_SUCCESS) {
    // Another format under the name says which, rather than "a header cut off".
    unsigned char magic[8] = {};
    if (std::FILE* f = std::fopen(path.c_str(), "rbe")) {
      const size_t n = std::fread(magic, 1, sizeof magic, f);
      std::fclose(f);
      if (n == 8 && std::memcmp(magic, "\x89PNG\r\n\x1a\n", 8) == 0) {
        out.damage = "a PNG file, not an EXR";
        return out;
      }
    }
    out.damage = (opened == EXR_ERR_FILE_BAD_HEADER ? "not an EXR file, or its header is cut off: "
                                                    : "its header does not read: ") + why(opened) + " (" + std::to_string(fileSize) + " bytes)";
    return out;
  }
  exr_context_t ctx = guard.ctx;
  int32_t parts = 0, count = 0;
  if (exr_get_count(ctx, &parts) != EXR_ERR_SUCCESS || parts < 1) {
    out.damage = "its header lists no part";
    return out;
  }
  // Every part (a multi-part frame: rgba and data) is checked alike.
  for (int32_t part = 0; part < parts; ++part) {
    const std::string which = parts > 1 ? "part " + std::to_string(part + 1) + " of " + std::to_string(parts) + ": " : "";
    exr_storage_t storage = EXR_STORAGE_LAST_TYPE;
    exr_attr_box2i_t window = {};
    int32_t chunks = 0, linesPerChunk = 0;
    if (exr_get_storage(ctx, part, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE) {
      out.damage = which + "not a scanline EXR, as Spindle writes";
      return out;
    }
    if (exr_get_data_window(ctx, part, &window) != EXR_ERR_SUCCESS || exr_get_chunk_count(ctx, part, &chunks) != EXR_ERR_SUCCESS ||
        exr_get_scanlines_per_chunk(ctx, part, &linesPerChunk) != EXR_ERR_SUCCESS || linesPerChunk < 1) {
      out.damage = which + "its header has no data window or chunk layout";
      return out;
    }
    if (part == 0) {
      out.width = window.max.x - window.min.x + 1;
      out.height = window.max.y - window.min.y + 1;
    }
    // Every chunk: its entry in the table, its leader, its data inside the file. A file cut
    // anywhere after the header fails one of these.
    for (int32_t c = 0; c < chunks; ++c) {
      exr_chunk_info_t info = {};
      lastExrError.clear();
      const exr_result_t rv = exr_read_scanline_chunk_info(ctx, part, window.min.y + c * linesPerChunk, &info);
      if (rv != EXR_ERR_SUCCESS) {
        out.damage = which + "chunk " + std::to_string(c + 1) + " of " + std::to_string(chunks) + " is cut off or damaged: " + why(rv);
        return out;
      }
      if (info.data_offset + info.packed_size > fileSize) {
        out.damage = which + "chunk " + std::to_string(c + 1) + " of " + std::to_string(chunks) + " ends at byte " +
                     std::to_string(info.data_offset + info.packed_size) + " of a " + std::to_string(fileSize) + "-byte file (cut off)";
        return out;
      }
    }
  }
  if (exr_get_attribute_count(ctx, 0, &count) != EXR_ERR_SUCCESS) count = 0;
  for (int32_t i = 0; i < count; ++i) {
    const exr_attribute_t* a = nullptr;
    if (exr_get_attribute_by_index(ctx, 0, EXR_ATTR_LIST_FILE_ORDER, i, &a) != EXR_ERR_SUCCESS || !a) continue;
    // The text forms frame_attributes.cpp gives: decimal ints, shortest floats.
    char buf[32];
    switch (a->type) {
      case EXR_ATTR_INT: out.attributes[a->name] = std::to_string(a->i); break;
      case EXR_ATTR_FLOAT: out.attributes[a->name].assign(buf, std::to_chars(buf, buf + sizeof buf, a->f).ptr); break;
      case EXR_ATTR_STRING:
        if (a->string && a->string->str) out.attributes[a->name].assign(a->string->str, static_cast<size_t>(a->string->length));
        break;
      default: break;
    }
  }
  return out;
}

}  // namespace spindle
