#pragma once
/// Cryptomatte's names and ids (Psyop's specification, as Nuke's and Fusion's decoders
/// read it): an object's or material's id is MurmurHash3_x86_32 of its name (UTF-8, seed
/// 0) as a float whose exponent is neither 0 nor 255; a layer's header key is the first
/// 7 hex digits of its name's hash; its manifest maps names to the ids' bits. The film
/// (trace) writes ids, the EXR writer (image) the manifest, validate the warnings: all
/// read these.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace spindle {

struct SceneDesc;

/// MurmurHash3_x86_32 (Austin Appleby's, public domain) of `bytes`.
std::uint32_t murmurHash3_32(std::string_view bytes, std::uint32_t seed = 0);

/// `hash` as Cryptomatte's float: bit 23 flipped when the exponent would be 0 (denormal)
/// or 255 (inf/NaN), so that every id survives float arithmetic and compositing.
float cryptomatteFloat(std::uint32_t hash);
/// cryptomatteFloat(murmurHash3_32(name)).
float cryptomatteId(std::string_view name);
/// The 8 lower-case hex digits of `id`'s bits, as the manifest gives them.
std::string cryptomatteHex(float id);

enum class CryptomatteKind : std::uint8_t { Object, Material };
inline constexpr int kCryptomatteKinds = 2;

/// CryptoObject, CryptoMaterial: the layer's name, and its channels' prefix.
std::string_view cryptomatteLayerName(CryptomatteKind kind);
/// The layer's header key: the first 7 hex digits of its name's hash.
std::string cryptomatteKey(std::string_view layerName);

/// The name each surface goes by in a layer of `scene`. Object layer: index 0 the ground
/// ("ground"), index i + 1 object i (what the film's object id names). Material layer:
/// the scene's materials, then "default" (what objects that name none are made of).
struct CryptomatteNames {
  std::vector<std::string> objects, materials;
  const std::vector<std::string>& of(CryptomatteKind k) const { return k == CryptomatteKind::Object ? objects : materials; }
};
CryptomatteNames cryptomatteNames(const SceneDesc& scene);

/// A layer's manifest, JSON: {"name":"8 hex digits",...}, names sorted, each once; only
/// the names a frame can show (the ground when there is one, the default material when
/// an object uses it).
std::string cryptomatteManifest(const SceneDesc& scene, CryptomatteKind kind);

/// Pairs of distinct names of a layer that hash to one id (their mattes would merge).
std::vector<std::pair<std::string, std::string>> cryptomatteCollisions(const SceneDesc& scene, CryptomatteKind kind);
/// The names two surfaces of a layer go by: an object named `ground` beside the ground
/// plane, a material named `default` beside the default one (object names are unique).
std::vector<std::string> cryptomatteSharedNames(const SceneDesc& scene, CryptomatteKind kind);

}  // namespace spindle
