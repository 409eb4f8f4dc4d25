// exportFrameAsObj (obj_export.h). Indices are 1-based and global, as OBJ counts them;
// numbers are printed with 9 significant digits (every float round-trips).
#include "spindle/geometry/obj_export.h"

#include <cstdio>

#include "spindle/animation/animation.h"
#include "spindle/geometry/mesh.h"

namespace spindle {

namespace {

std::string materialName(const SceneDesc& scene, int index) {
  return index >= 0 ? scene.materials[static_cast<size_t>(index)].name : std::string("spindle_default");
}

void line(std::string& out, const char* fmt, double a, double b, double c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  out += buf;
}

}  // namespace

ObjExport exportFrameAsObj(const SceneDesc& scene, double frame, const std::string& mtlFile, double groundHalfSize) {
  ObjExport e;
  char head[64];
  std::snprintf(head, sizeof head, "%.9g", frame);
  e.obj = "# Spindle " SPINDLE_VERSION ": '" + scene.file + "' at frame " + head + "\nmtllib " + mtlFile + "\n";
  // Materials: the diffuse colour (Kd) of each, and the default for objects without one.
  e.mtl = "# Spindle " SPINDLE_VERSION ": the diffuse colours of '" + scene.file + "'\n";
  for (const MaterialDesc& m : scene.materials) {
    e.mtl += "newmtl " + m.name + "\n";
    const glm::dvec3 kd = m.baseWeight * m.baseColor;  // the base albedo
    line(e.mtl, "Kd %.9g %.9g %.9g\n", kd.x, kd.y, kd.z);
  }
  const MaterialDesc fallback;
  e.mtl += "newmtl spindle_default\n";
  line(e.mtl, "Kd %.9g %.9g %.9g\n", fallback.baseColor.x, fallback.baseColor.y, fallback.baseColor.z);

  const FrameState state = evaluate(scene, frame);
  size_t vertexBase = 1, normalBase = 1;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectDesc& object = scene.objects[i];
    const ObjectState& o = state.objects[i];
    if (!isVisible(o)) continue;  // a zero scale: nothing to trace
    const TriangleMesh mesh = buildRevolvedMesh(scene.shapes[static_cast<size_t>(object.shape)]);
    const glm::dmat4& m = o.worldFromObject;
    const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(glm::dmat3(m)));
    e.obj += "o " + object.name + "\nusemtl " + materialName(scene, object.material) + "\n";
    for (const glm::vec3& p : mesh.positions) {
      const glm::dvec3 w = glm::dvec3(m * glm::dvec4(glm::dvec3(p), 1.0));
      line(e.obj, "v %.9g %.9g %.9g\n", w.x, w.y, w.z);
    }
    for (const glm::vec3& n : mesh.normals) {
      const glm::dvec3 w = glm::normalize(normalMatrix * glm::dvec3(n));
      line(e.obj, "vn %.9g %.9g %.9g\n", w.x, w.y, w.z);
    }
    // A mirroring scale (negative determinant) turns the winding inside out: keep it outward.
    const bool flip = glm::determinant(glm::dmat3(m)) < 0;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      glm::uvec3 v = mesh.triangles[t], n = mesh.normalIndices[t];
      if (flip) std::swap(v.y, v.z), std::swap(n.y, n.z);
      char buf[160];
      std::snprintf(buf, sizeof buf, "f %zu//%zu %zu//%zu %zu//%zu\n", vertexBase + v.x, normalBase + n.x, vertexBase + v.y,
                    normalBase + n.y, vertexBase + v.z, normalBase + n.z);
      e.obj += buf;
    }
    vertexBase += mesh.positions.size();
    normalBase += mesh.normals.size();
    e.vertices += static_cast<int>(mesh.positions.size());
    e.triangles += static_cast<int>(mesh.triangles.size());
    ++e.objects;
  }
  if (scene.ground.enabled) {
    const double h = scene.ground.height, s = groundHalfSize;
    e.obj += "o ground\nusemtl " + materialName(scene, scene.ground.material) + "\n";
    for (const auto& [x, y] : {std::pair{-s, -s}, std::pair{s, -s}, std::pair{s, s}, std::pair{-s, s}}) line(e.obj, "v %.9g %.9g %.9g\n", x, y, h);
    e.obj += "vn 0 0 1\n";
    char buf[160];
    std::snprintf(buf, sizeof buf, "f %zu//%zu %zu//%zu %zu//%zu\nf %zu//%zu %zu//%zu %zu//%zu\n", vertexBase, normalBase, vertexBase + 1,
                  normalBase, vertexBase + 2, normalBase, vertexBase, normalBase, vertexBase + 2, normalBase, vertexBase + 3, normalBase);
    e.obj += buf;
    e.vertices += 4;
    e.triangles += 2;
    ++e.objects;
  }
  return e;
}

}  // namespace spindle
