#pragma once
// The scene as the kernels read it, fixed for the life of a Renderer: the accelerator,
// render-ready materials and lights, the ground, the film's settings and the sample
// patterns. Made once by the Renderer.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "trace/embree_accel.h"
#include "trace/bsdf.h"
#include "trace/environment.h"
#include "trace/lights.h"
#include "trace/material_maps.h"
#include "spindle/scene/passes.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// What the tracer reads; fixed for the life of a Renderer.
struct TracerScene {
  const EmbreeAccel* accel = nullptr;
  std::vector<Material> materials;  // the scene's, then the default
  MaterialTable materialTable;      // the same, as the decoder gathers them
  std::vector<Light> lights;
  Background background;
  const EnvironmentMap* environment = nullptr;  // in place of the background: a lat-long map, a light under both integrators
  int environmentSamples = 0;                   // ... its light samples per shading point under `direct`
  const std::vector<TextureImage>* textures = nullptr;  // the materials' images (null: none)
  std::vector<MaterialMaps> maps;               // per material (materials' order)
  glm::vec3 ambient{0};
  bool ground = false;
  float groundHeight = 0, checkerSize = 1;
  int groundMaterial = 0, checkerMaterial = -1;
  int width = 1, height = 1, samples = 1, maxDepth = 0;
  std::uint64_t seed = 0;
  PassSet passes;                       // render.passes
  float depthSky = kNoDepth;            // render.depth.sky: the depth pass where no surface is
  // render.cryptomatte: per layer (CryptomatteKind), the id (its float's bits) of each
  // object id (0: the ground) or material index; empty for a layer not asked for. The
  // ranks per pixel.
  std::array<std::vector<std::uint32_t>, kCryptomatteKinds> cryptomatteIds;
  int cryptomatteRanks = 0;
  bool transparentFilm = false;         // camera rays add no sky; A = coverage (else 1)
  bool path = false;                    // render.integrator: path (path_integrator.cpp), else direct
  // Under direct without an environment map, a packet of diffuse and rough dielectric
  // lobes only holds the closure's fields that light sampling reads (surface_packet.h).
  bool leanClosures = false;
  LightSampling lightSampling = LightSampling::Mis;
  float clamp = 0;                      // path: the largest channel of an indirect contribution; 0: off
  float noiseThreshold = 0;             // adaptive sampling (render.noise_threshold); 0: off
  int minSamples = 0;                   // ... the samples a pixel takes before it may stop
  bool emissive = false;                // a material emits: hits add its emission
  bool randomLights = false;            // an area light: shading draws random numbers
  bool shadowsThrough = false;          // a cut-out, or glass under direct: shadow rays pass through, dimmed (addThrough)
  std::vector<glm::vec2> samplePattern;  // stratified offsets, shifted per pixel
  std::vector<float> timePattern;        // stratified shutter times in [0, 1), shifted per pixel
};

}  // namespace spindle
