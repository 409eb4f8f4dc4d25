// libpng behind writePng (png_file.h). libpng reports errors by longjmp, so everything
// between setjmp and the end of the write is plain data prepared beforehand: no C++
// object with a destructor lives in that frame. Rows are encoded one at a time, so a
// frame needs one row of scratch, not a second image.
#include "image/png_file.h"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <vector>

#include "image/deflate.h"
#include "image/display_transform.h"
#include "image/frame_attributes.h"
#include "image/srgb8.h"
#include "spindle/error.h"

namespace spindle {

namespace {

struct PngJob {
  const Framebuffer* fb;
  RowProgress* rows;  // null: every row is final
  bool abandoned;
  bool wide, alpha;
  std::FILE* file;
  png_text* texts;
  int textCount;
  std::uint8_t* row;  // one row of output samples
  png_time when;      // tIME
  const DisplayTransform* display;  // render.color's, in place of the sRGB curve; null: none
  float* displayRow;                // its row of RGB
  char error[256];
};

void onError(png_structp png, png_const_charp message) {
  auto* job = static_cast<PngJob*>(png_get_error_ptr(png));
  std::snprintf(job->error, sizeof job->error, "%s", message);
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

/// One row of sRGB code values, big-endian when 16 bit. PNG's alpha is straight
/// (unassociated) and linear: colour is divided by coverage where it is partial (a
/// transparent film's premultiplied RGB); on an opaque film A = 1 changes nothing.
void encodeRow(const PngJob& job, int y) {
  const Framebuffer& fb = *job.fb;
  const int nc = job.alpha ? 4 : 3;
  const float* in = fb.rgba.data() + static_cast<size_t>(y) * static_cast<size_t>(fb.width) * 4;
  std::uint8_t* out = job.row;
  if (job.display) {
    // OpenColorIO's display and view: code values, quantised as they are.
    float* rgb = job.displayRow;
    for (int x = 0; x < fb.width; ++x) {
      const float a = std::clamp(in[4 * x + 3], 0.0f, 1.0f);
      const float unassociate = job.alpha && a > 0 && a < 1 ? 1 / a : 1;
      for (int c = 0; c < 3; ++c) rgb[3 * x + c] = in[4 * x + c] * unassociate;
    }
    job.display->apply(rgb, fb.width);
    const float scale = job.wide ? 65535.0f : 255.0f;
    for (int x = 0; x < fb.width; ++x)
      for (int c = 0; c < nc; ++c) {
        const float v = c == 3 ? in[4 * x + 3] : rgb[3 * x + c];
        const auto q = static_cast<unsigned>(std::floor(std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) * scale + 0.5f));
        if (job.wide) *out++ = static_cast<std::uint8_t>(q >> 8);
        *out++ = static_cast<std::uint8_t>(q & 0xff);
      }
    return;
  }
  for (int x = 0; x < fb.width; ++x, in += 4) {
    const float a = std::clamp(in[3], 0.0f, 1.0f);
    const float unassociate = job.alpha && a > 0 && a < 1 ? 1 / a : 1;
    if (!job.wide) {
      for (int c = 0; c < 3; ++c) *out++ = srgb8(in[c] * unassociate);
      if (job.alpha) *out++ = static_cast<std::uint8_t>(std::floor(a * 255.0f + 0.5f));
      continue;
    }
    for (int c = 0; c < nc; ++c) {
      const float v = c == 3 ? a : linearToSrgb(in[c] * unassociate);
      const auto q = static_cast<unsigned>(std::floor(v * 65535.0f + 0.5f));
      *out++ = static_cast<std::uint8_t>(q >> 8);
      *out++ = static_cast<std::uint8_t>(q & 0xff);
    }
  }
}

/// The libpng calls; false with job.error set when libpng gave up.
bool encode(PngJob& job) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &job, &onError, &onWarning);
  if (!png) {
    std::snprintf(job.error, sizeof job.error, "libpng could not start (out of memory)");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    if (!info) std::snprintf(job.error, sizeof job.error, "libpng could not start (out of memory)");
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_init_io(png, job.file);
  // No row filter, zlib level 5 and its default strategy. Frames 1, 24 and 48 of the five
  // scenes come to 2% less than OpenImageIO's files (libpng's adaptive filters, level 6:
  // 2.38 MB against 2.33), and a 640x360 frame encodes in 16 ms instead of 60. Level 6
  // would be 4% smaller again at 28 ms; 4, 5% larger at 12.
  png_set_compression_level(png, 5);
  png_set_compression_strategy(png, 0 /* Z_DEFAULT_STRATEGY */);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_set_IHDR(png, info, static_cast<png_uint_32>(job.fb->width), static_cast<png_uint_32>(job.fb->height), job.wide ? 16 : 8,
               job.alpha ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // (Through an OpenColorIO display the file holds that display's code values, which
  // PNG's chunks cannot name: none is claimed.)
  if (!job.display) png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_ABSOLUTE);
  png_set_oFFs(png, info, 0, 0, PNG_OFFSET_PIXEL);
  png_set_tIME(png, info, &job.when);
  png_set_text(png, info, job.texts, job.textCount);
  png_write_info(png, info);
  int ready = job.rows ? job.rows->ready() : job.fb->height;
  for (int y = 0; y < job.fb->height; ++y) {
    if (y >= ready) {
      if (!job.rows->waitFor(y + 1)) {
        job.abandoned = true;
        png_destroy_write_struct(&png, &info);
        return false;
      }
      ready = job.rows->ready();
    }
    encodeRow(job, y);
    png_write_row(png, job.row);
  }
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void writePng(const std::string& path, const Framebuffer& fb, const RenderSettings& settings, const FrameMetadata& meta,
              RowProgress* rows) {
  // Text chunks: OpenImageIO's colour-space key (it reads the file back as sRGB; not
  // through an OpenColorIO view, whose output it cannot name), then the frame's attributes.
  std::vector<FrameAttribute> attrs = frameAttributes(meta);
  if (!settings.color.any()) attrs.insert(attrs.begin(), FrameAttribute{FrameAttribute::Kind::String, "oiio:ColorSpace", 0, 0, "sRGB"});
  std::vector<png_text> texts(attrs.size());
  for (size_t i = 0; i < attrs.size(); ++i) {
    texts[i] = {};
    texts[i].compression = PNG_TEXT_COMPRESSION_NONE;
    texts[i].key = const_cast<char*>(attrs[i].name.c_str());
    texts[i].text = const_cast<char*>(attrs[i].text.c_str());
    texts[i].text_length = attrs[i].text.size();
  }
  PngJob job = {};
  job.fb = &fb;
  job.rows = rows;
  job.when = {2000, 1, 1, 0, 0, 0};  // kFixedDateTime
  if (meta.writtenAt != 0) {
    const std::time_t t = static_cast<std::time_t>(meta.writtenAt);
    std::tm utc{};
    gmtime_r(&t, &utc);  // (tIME is UTC)
    job.when = {static_cast<png_uint_16>(utc.tm_year + 1900), static_cast<png_byte>(utc.tm_mon + 1), static_cast<png_byte>(utc.tm_mday),
                static_cast<png_byte>(utc.tm_hour), static_cast<png_byte>(utc.tm_min), static_cast<png_byte>(utc.tm_sec)};
  }
  job.wide = settings.pngBitDepth == 16;
  job.alpha = settings.pngAlpha;
  std::vector<float> displayRow;
  if (settings.color.any()) {
    job.display = &displayTransformFor(settings.color);
    displayRow.resize(3 * static_cast<size_t>(fb.width));
    job.displayRow = displayRow.data();
  }
  std::vector<std::uint8_t> row(static_cast<size_t>(fb.width) * (job.alpha ? 4 : 3) * (job.wide ? 2 : 1));
  job.row = row.data();
  job.texts = texts.data();
  job.textCount = static_cast<int>(texts.size());
  job.file = std::fopen(path.c_str(), "wb");
  if (!job.file) throw IoError(std::string("cannot open for writing: ") + std::strerror(errno), errno);
  errno = 0;
  const bool encoded = encode(job);
  // A failed fwrite is libpng's "Write Error": errno says why (disk full, quota).
  int ioErrno = std::ferror(job.file) ? errno : 0;
  if (std::fflush(job.file) != 0 && ioErrno == 0) ioErrno = errno;
  if (std::fclose(job.file) != 0 && ioErrno == 0) ioErrno = errno;
  if (job.abandoned) throw FrameAbandoned{};
  if (ioErrno != 0) throw IoError(std::strerror(ioErrno), ioErrno);
  if (!encoded) throw RenderError(std::string("cannot encode PNG: ") + job.error);
}

FrameFileHeader inspectPng(const std::string& path) {
  FrameFileHeader out;
  std::FILE* file = std::fopen(path.c_str(), "rbe");
  if (!file) {
    out.damage = std::string("cannot read it: ") + std::strerror(errno);
    return out;
  }
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{file};
  std::fseek(file, 0, SEEK_END);
  const long size = std::ftell(file);
  std::fseek(file, 0, SEEK_SET);
  const std::string bytes = " (" + std::to_string(size) + " bytes)";
  if (size == 0) {
    out.damage = "empty (0 bytes)";
    return out;
  }
  unsigned char signature[8];
  if (std::fread(signature, 1, 8, file) != 8 || png_sig_cmp(signature, 0, 8) != 0) {
    out.damage = "not a PNG file" + bytes;
    return out;
  }
  auto be32 = [](const unsigned char* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
  };
  long at = 8;
  bool header = false;
  std::vector<unsigned char> data;
  for (int index = 1;; ++index) {
    unsigned char lead[8];
    if (std::fread(lead, 1, 8, file) != 8) {
      out.damage = "cut off after " + std::to_string(at) + " bytes: no IEND chunk" + bytes;
      return out;
    }
    const std::uint32_t length = be32(lead);
    const std::string type(reinterpret_cast<const char*>(lead + 4), 4);
    if (length > 0x7fffffffu || at + 12 + static_cast<long>(length) > size) {
      out.damage = "chunk " + std::to_string(index) + " (" + type + ") runs past the end of the file: cut off" + bytes;
      return out;
    }
    if (!header && type != "IHDR") {
      out.damage = "its first chunk is not IHDR" + bytes;
      return out;
    }
    // The data and CRC of every chunk but the image data (which may be most of the file).
    if (type == "IDAT") {
      std::fseek(file, static_cast<long>(length) + 4, SEEK_CUR);
    } else {
      data.resize(length + 4);
      if (std::fread(data.data(), 1, data.size(), file) != data.size()) {
        out.damage = "cut off in chunk " + std::to_string(index) + " (" + type + ")" + bytes;
        return out;
      }
      const std::uint32_t crc = crc32Of(crc32Of(0, lead + 4, 4), data.data(), length);
      if (crc != be32(data.data() + length)) {
        out.damage = "chunk " + std::to_string(index) + " (" + type + ") fails its CRC" + bytes;
        return out;
      }
      if (type == "IHDR" && length >= 8) {
        out.width = static_cast<int>(be32(data.data()));
        out.height = static_cast<int>(be32(data.data() + 4));
        header = true;
      } else if (type == "tEXt") {
        const auto nul = std::find(data.begin(), data.begin() + length, 0);
        if (nul != data.begin() + length)
          out.attributes[std::string(data.begin(), nul)] = std::string(nul + 1, data.begin() + length);
      } else if (type == "IEND") {
        return out;
      }
    }
    at += 12 + static_cast<long>(length);
  }
}

}  // namespace spindle
