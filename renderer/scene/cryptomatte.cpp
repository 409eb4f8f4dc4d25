#include "spindle/scene/cryptomatte.h"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <map>

#include "spindle/scene/scene.h"

namespace spindle {

namespace {

constexpr std::uint32_t rotl(std::uint32_t x, int r) { return (x << r) | (x >> (32 - r)); }

/// Which of cryptomatteNames' materials some surface is made of (the last: the default).
std::vector<bool> usedMaterials(const SceneDesc& scene) {
  std::vector<bool> used(scene.materials.size() + 1, false);
  for (const ObjectDesc& o : scene.objects) used[o.material >= 0 ? static_cast<size_t>(o.material) : scene.materials.size()] = true;
  if (scene.ground.enabled) {
    used[scene.ground.material >= 0 ? static_cast<size_t>(scene.ground.material) : scene.materials.size()] = true;
    if (scene.ground.checkerMaterial >= 0) used[static_cast<size_t>(scene.ground.checkerMaterial)] = true;
  }
  return used;
}

/// The names the layer can show, each once, sorted.
std::vector<std::string> shownNames(const SceneDesc& scene, CryptomatteKind kind) {
  std::vector<std::string> names;
  if (kind == CryptomatteKind::Object) {
    if (scene.ground.enabled) names.emplace_back("ground");
    for (const ObjectDesc& o : scene.objects) names.push_back(o.name);
  } else {
    const CryptomatteNames all = cryptomatteNames(scene);
    const std::vector<bool> used = usedMaterials(scene);
    for (size_t k = 0; k < used.size(); ++k)
      if (used[k]) names.push_back(all.materials[k]);
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

void appendJsonString(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else out += c;  // UTF-8 passes through
  }
  out += '"';
}

}  // namespace

std::uint32_t murmurHash3_32(std::string_view bytes, std::uint32_t seed) {
  constexpr std::uint32_t c1 = 0xcc9e2d51, c2 = 0x1b873593;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t len = bytes.size(), blocks = len / 4;
  std::uint32_t h = seed;
  for (size_t i = 0; i < blocks; ++i) {
    std::uint32_t k;
    std::memcpy(&k, data + 4 * i, 4);  // little-endian, as the reference reads it on x86
    k *= c1, k = rotl(k, 15), k *= c2;
    h ^= k, h = rotl(h, 13), h = h * 5 + 0xe6546b64;
  }
  const unsigned char* tail = data + 4 * blocks;
  std::uint32_t k = 0;
  switch (len & 3) {
    case 3: k ^= static_cast<std::uint32_t>(tail[2]) << 16; [[fallthrough]];
    case 2: k ^= static_cast<std::uint32_t>(tail[1]) << 8; [[fallthrough]];
    case 1:
      k ^= tail[0];
      k *= c1, k = rotl(k, 15), k *= c2, h ^= k;
  }
  h ^= static_cast<std::uint32_t>(len);
  h ^= h >> 16, h *= 0x85ebca6b, h ^= h >> 13, h *= 0xc2b2ae35, h ^= h >> 16;
  return h;
}

float cryptomatteFloat(std::uint32_t hash) {
  const std::uint32_t exponent = (hash >> 23) & 0xffu;
  if (exponent == 0 || exponent == 255) hash ^= 1u << 23;
  return std::bit_cast<float>(hash);
}

float cryptomatteId(std::string_view name) { return cryptomatteFloat(murmurHash3_32(name)); }

std::string cryptomatteHex(float id) {
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", std::bit_cast<std::uint32_t>(id));
  return buf;
}

std::string_view cryptomatteLayerName(CryptomatteKind kind) {
  return kind == CryptomatteKind::Object ? "CryptoObject" : "CryptoMaterial";
}

std::string cryptomatteKey(std::string_view layerName) {
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", murmurHash3_32(layerName));
  return std::string(buf, 7);
}

CryptomatteNames cryptomatteNames(const SceneDesc& scene) {
  CryptomatteNames n;
  n.objects.emplace_back("ground");
  for (const ObjectDesc& o : scene.objects) n.objects.push_back(o.name);
  for (const MaterialDesc& m : scene.materials) n.materials.push_back(m.name);
  n.materials.emplace_back("default");
  return n;
}

std::string cryptomatteManifest(const SceneDesc& scene, CryptomatteKind kind) {
  std::string json = "{";
  for (const std::string& name : shownNames(scene, kind)) {
    if (json.size() > 1) json += ',';
    appendJsonString(json, name);
    json += ':';
    appendJsonString(json, cryptomatteHex(cryptomatteId(name)));
  }
  return json + "}";
}

std::vector<std::string> cryptomatteSharedNames(const SceneDesc& scene, CryptomatteKind kind) {
  std::vector<std::string> shared;
  if (kind == CryptomatteKind::Object) {
    if (scene.ground.enabled && std::any_of(scene.objects.begin(), scene.objects.end(), [](const ObjectDesc& o) { return o.name == "ground"; }))
      shared.emplace_back("ground");
    return shared;
  }
  const std::vector<bool> used = usedMaterials(scene);
  bool namedDefault = false;
  for (size_t k = 0; k < scene.materials.size(); ++k) namedDefault |= used[k] && scene.materials[k].name == "default";
  if (used.back() && namedDefault) shared.emplace_back("default");
  return shared;
}

std::vector<std::pair<std::string, std::string>> cryptomatteCollisions(const SceneDesc& scene, CryptomatteKind kind) {
  std::map<std::uint32_t, std::string> seen;
  std::vector<std::pair<std::string, std::string>> collisions;
  for (const std::string& name : shownNames(scene, kind)) {
    const auto [it, fresh] = seen.emplace(std::bit_cast<std::uint32_t>(cryptomatteId(name)), name);
    if (!fresh) collisions.emplace_back(it->second, name);
  }
  return collisions;
}

}  // namespace spindle
