// The image module's texture system (texture_set.h): OpenImageIO's TextureSystem.
#include <atomic>
#include <memory>

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include "image/texture_set.h"

namespace spindle {

namespace {

OIIO::Tex::Wrap oiioWrap(TextureWrap w) {
  switch (w) {
    case TextureWrap::Periodic: return OIIO::Tex::Wrap::Periodic;
    case TextureWrap::Clamp: return OIIO::Tex::Wrap::Clamp;
    case TextureWrap::Black: return OIIO::Tex::Wrap::Black;
    case TextureWrap::Mirror: return OIIO::Tex::Wrap::Mirror;
  }
  return OIIO::Tex::Wrap::Periodic;
}

class OiioTextureSet final : public TextureSet {
 public:
  OiioTextureSet() : ts_(OIIO::TextureSystem::create(false)) {
    // Plain (untiled, unmipped) images get their mip levels made on first use; the
    // cache stays under its default size, reading tiles as lookups need them.
    ts_->attribute("automip", 1);
    ts_->attribute("autotile", 64);
    ts_->attribute("max_memory_MB", 2048.0f);
  }
  ~OiioTextureSet() override { OIIO::TextureSystem::destroy(ts_); }

  int open(const std::string& path, TextureFileInfo& info, std::string& error) override {
    const OIIO::ustring name(path);
    OIIO::ImageSpec spec;
    if (!ts_->get_imagespec(name, 0, spec)) {
      error = ts_->geterror();
      if (error.empty()) error = "not an image OpenImageIO reads";
      return -1;
    }
    info.width = spec.width, info.height = spec.height, info.channels = spec.nchannels;
    info.floating = spec.format.is_floating_point();
    OIIO::TextureSystem::TextureHandle* h = ts_->get_texture_handle(name);
    if (!h || !ts_->good(h)) {
      error = ts_->geterror();
      return -1;
    }
    handles_.push_back(h);
    return static_cast<int>(handles_.size()) - 1;
  }

  bool lookup(int texture, TextureWrap wrap, std::uint32_t mask, const float* s, const float* t, const float* dsdx, const float* dtdx,
              const float* dsdy, const float* dtdy, int channels, float* out, std::string& error, float* dds,
              float* ddt) const override {
    // Point by point: OpenImageIO 2.4's batched call gave some lanes another lane's
    // values (a checker's squares speckled with the other colour), its per-point one not.
    OIIO::TextureOpt opt;
    opt.swrap = opt.twrap = static_cast<OIIO::TextureOpt::Wrap>(oiioWrap(wrap));
    opt.mipmode = OIIO::TextureOpt::MipModeTrilinear;
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    opt.fill = 0;
    OIIO::TextureSystem::Perthread* thread = ts_->get_perthread_info();
    OIIO::TextureSystem::TextureHandle* handle = handles_[static_cast<size_t>(texture)];
    lookups_.fetch_add(static_cast<std::uint64_t>(__builtin_popcount(mask)), std::memory_order_relaxed);
    bool ok = true;
    for (int i = 0; i < kTextureBatch; ++i) {
      if (((mask >> i) & 1u) == 0) continue;
      float r[4], a[4], b[4];
      ok &= ts_->texture(handle, thread, opt, s[i], t[i], dsdx[i], dtdx[i], dsdy[i], dtdy[i], channels, r, dds ? a : nullptr, ddt ? b : nullptr);
      for (int c = 0; c < channels; ++c) {
        out[c * kTextureBatch + i] = r[c];
        if (dds) dds[c * kTextureBatch + i] = a[c], ddt[c * kTextureBatch + i] = b[c];
      }
    }
    if (ok) return true;
    error = ts_->geterror();
    if (error.empty()) error = "the texture system could not read it";
    return false;
  }

  TextureStats stats() const override {
    TextureStats st;
    st.lookups = lookups_.load(std::memory_order_relaxed);
    long long bytes = 0;
    int files = 0;
    ts_->getattribute("stat:bytes_read", OIIO::TypeDesc::INT64, &bytes);
    ts_->getattribute("total_files", OIIO::TypeDesc::INT, &files);
    st.bytesRead = static_cast<std::uint64_t>(bytes), st.filesOpen = files;
    return st;
  }

 private:
  OIIO::TextureSystem* ts_;
  std::vector<OIIO::TextureSystem::TextureHandle*> handles_;
  mutable std::atomic<std::uint64_t> lookups_{0};
};

}  // namespace

std::unique_ptr<TextureSet> makeOiioTextureSet() { return std::make_unique<OiioTextureSet>(); }

}  // namespace spindle
