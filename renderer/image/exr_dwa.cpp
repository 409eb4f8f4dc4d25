// The DWA module (spindle-exr-dwa.so; see exr_dwa_module.h): DWAA/DWAB frames through
// OpenEXR's C++ library (Imf), with the channels and attributes exr_file.cpp writes.
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <vector>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfChromaticitiesAttribute.h>
#include <OpenEXR/ImfRationalAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>

#include "image/exr_dwa_module.h"
#include "image/frame_attributes.h"
#include "image/module_entry.h"

namespace spindle {

namespace {

/// The file under Imf's writer: its own std::ofstream would drop the error of a last
/// flush on a full disk (in a destructor), and keep no errno. Every failure here throws
/// IoError with the system's number, which Imf passes on as it is (not one of its own).
class FdStream : public Imf::OStream {
 public:
  explicit FdStream(const std::string& path) : Imf::OStream(path.c_str()) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError(std::string("cannot open for writing: ") + std::strerror(errno), errno);
  }
  ~FdStream() override {
    if (fd_ >= 0) ::close(fd_);
  }
  void write(const char c[], int n) override {
    size_t done = 0;
    while (done < static_cast<size_t>(n)) {
      const ssize_t k = ::pwrite(fd_, c + done, static_cast<size_t>(n) - done, static_cast<off_t>(pos_ + done));
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) {
        error_ = k < 0 ? errno : ENOSPC;  // kept: Imf's destructor swallows what it throws
        throw IoError(std::strerror(error_), error_);
      }
      done += static_cast<size_t>(k);
    }
    pos_ += done;
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }
  /// Closes the file; throws the first write error, even one Imf swallowed.
  void close() {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0 && error_ == 0) error_ = errno;
    if (error_ != 0) throw IoError(std::strerror(error_), error_);
  }

 private:
  int fd_ = -1;
  int error_ = 0;
  uint64_t pos_ = 0;
};

/// The frame's attributes (exrAttributes) into `header`.
void insertAttributes(Imf::Header& header, const FrameMetadata& meta, bool dwa) {
  if (dwa) header.insert("dwaCompressionLevel", Imf::FloatAttribute(45.0f));  // as OpenImageIO wrote it
  for (const FrameAttribute& a : exrAttributes(meta)) {
    const std::array<float, 16>& v = a.floats;
    switch (a.kind) {
      case FrameAttribute::Kind::Int: header.insert(a.name, Imf::IntAttribute(a.intValue)); break;
      case FrameAttribute::Kind::Float: header.insert(a.name, Imf::FloatAttribute(a.floatValue)); break;
      case FrameAttribute::Kind::String: header.insert(a.name, Imf::StringAttribute(a.text)); break;
      case FrameAttribute::Kind::M44f:
        header.insert(a.name, Imf::M44fAttribute(Imath::M44f(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10],
                                                             v[11], v[12], v[13], v[14], v[15])));
        break;
      case FrameAttribute::Kind::V2f: header.insert(a.name, Imf::V2fAttribute(Imath::V2f(v[0], v[1]))); break;
      case FrameAttribute::Kind::Chromaticities:
        header.insert(a.name, Imf::ChromaticitiesAttribute(Imf::Chromaticities(Imath::V2f(v[0], v[1]), Imath::V2f(v[2], v[3]),
                                                                               Imath::V2f(v[4], v[5]), Imath::V2f(v[6], v[7]))));
        break;
      case FrameAttribute::Kind::Rational:
        header.insert(a.name, Imf::RationalAttribute(Imf::Rational(a.intValue, a.denominator)));
        break;
    }
  }
}

/// Imf's writer takes each channel in the file's own type: half channels are converted
/// first, with Imath's rounding (as the Core path's); float ones are read in place. With
/// channels in part 1, two parts: `rgba` (DWA) and `data` (ZIP, lossless).
void writeDwa(const std::string& path, const Framebuffer& fb, const exr_dwa_module::Channel* channels, int count, bool dwab,
              const FrameMetadata& meta) {
  bool multi = false;
  for (int k = 0; k < count; ++k) multi |= channels[k].part == 1;
  std::vector<Imf::Header> headers(multi ? 2 : 1, Imf::Header(fb.width, fb.height));
  std::vector<Imf::FrameBuffer> slices(headers.size());
  for (size_t p = 0; p < headers.size(); ++p) {
    Imf::Header& header = headers[p];
    header.compression() = p == 0 ? (dwab ? Imf::DWAB_COMPRESSION : Imf::DWAA_COMPRESSION) : Imf::ZIP_COMPRESSION;
    if (p == 0) header.dwaCompressionLevel() = 45.0f;
    insertAttributes(header, meta, p == 0);
    if (multi) {
      header.setName(p == 0 ? "rgba" : "data");
      header.setType(Imf::SCANLINEIMAGE);
    }
  }
  std::vector<std::vector<half>> halves;
  halves.reserve(static_cast<size_t>(count));
  const size_t n = fb.pixelCount(), w = static_cast<size_t>(fb.width);
  for (int k = 0; k < count; ++k) {
    const exr_dwa_module::Channel& c = channels[k];
    const auto components = static_cast<size_t>(c.components);
    const auto p = static_cast<size_t>(multi ? c.part : 0);
    if (c.half) {
      headers[p].channels().insert(c.name, Imf::Channel(Imf::HALF));
      std::vector<half>& h = halves.emplace_back(n);
      for (size_t i = 0; i < n; ++i) h[i] = half(c.buffer[i * components + static_cast<size_t>(c.offset)]);
      slices[p].insert(c.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(h.data()), sizeof(half), sizeof(half) * w));
    } else {
      headers[p].channels().insert(c.name, Imf::Channel(Imf::FLOAT));
      const size_t xStride = sizeof(float) * components;
      slices[p].insert(c.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(c.buffer + c.offset)), xStride,
                                          xStride * w));
    }
  }
  FdStream file(path);
  if (!multi) {
    Imf::OutputFile out(file, headers[0], 1);
    out.setFrameBuffer(slices[0]);
    out.writePixels(fb.height);
  } else {
    Imf::MultiPartOutputFile out(file, headers.data(), static_cast<int>(headers.size()), false, 1);
    for (int p = 0; p < static_cast<int>(headers.size()); ++p) {
      Imf::OutputPart part(out, p);
      part.setFrameBuffer(slices[static_cast<size_t>(p)]);
      part.writePixels(fb.height);
    }
  }  // the line offset tables are written here
  file.close();
}

modules::ModuleStatus writeEntry(const std::string& path, const Framebuffer& fb, const exr_dwa_module::Channel* channels, int count,
                                 bool dwab, const FrameMetadata& meta) {
  return modules::guarded([&] { writeDwa(path, fb, channels, count, dwab, meta); });
}

const exr_dwa_module::Api kApi = {modules::headerFor<exr_dwa_module::Api>(exr_dwa_module::kAbiVersion), sizeof(Framebuffer),
                                  sizeof(FrameMetadata), &writeEntry};

}  // namespace

}  // namespace spindle

SPINDLE_MODULE_ENTRY const spindle::modules::ModuleHeader* spindle_exr_dwa_module() { return &spindle::kApi.header; }
