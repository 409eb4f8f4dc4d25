#pragma once
/// A frame's geometry as Wavefront OBJ (with an MTL of the materials' diffuse colours):
/// the meshes Spindle traces, placed by the frame's transforms, for other renderers and
/// tools (Embree's own path tracer, Blender, MeshLab).
#include <string>

#include "spindle/scene/scene.h"

namespace spindle {

struct ObjExport {
  std::string obj, mtl;  ///< the two files' text
  int objects = 0, vertices = 0, triangles = 0;
};

/// Every object visible at `frame`, its mesh in world space (positions by worldFromObject,
/// normals by its inverse transpose), one `o` group and `usemtl` each; the ground, when the
/// scene has one, as a square of half-size `groundHalfSize` centred under the origin.
/// `mtlFile` is the name the OBJ's `mtllib` line gives.
ObjExport exportFrameAsObj(const SceneDesc& scene, double frame, const std::string& mtlFile, double groundHalfSize = 100);

}  // namespace spindle
