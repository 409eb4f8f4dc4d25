// spindle export-mesh's OBJ: the traced meshes where the frame puts them.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "spindle/geometry/mesh.h"
#include "spindle/geometry/obj_export.h"
#include "spindle/scene/scene_loader.h"

using namespace spindle;

namespace {

struct Obj {
  std::vector<glm::dvec3> v, vn;
  std::vector<std::array<int, 6>> f;  // v, vn per corner (1-based)
  std::vector<std::string> objects, materials;
};

Obj parse(const std::string& text) {
  Obj o;
  std::istringstream in(text);
  std::string tag;
  while (in >> tag) {
    if (tag == "v" || tag == "vn") {
      glm::dvec3 p;
      in >> p.x >> p.y >> p.z;
      (tag == "v" ? o.v : o.vn).push_back(p);
    } else if (tag == "f") {
      std::array<int, 6> c{};
      for (int k = 0; k < 3; ++k) {
        std::string corner;
        in >> corner;
        const size_t slashes = corner.find("//");
        c[static_cast<size_t>(2 * k)] = std::stoi(corner.substr(0, slashes));
        c[static_cast<size_t>(2 * k + 1)] = std::stoi(corner.substr(slashes + 2));
      }
      o.f.push_back(c);
    } else if (tag == "o" || tag == "usemtl") {
      std::string name;
      in >> name;
      (tag == "o" ? o.objects : o.materials).push_back(name);
    } else {
      std::string rest;
      std::getline(in, rest);
    }
  }
  return o;
}

}  // namespace

// A sphere of radius 1 scaled by 2 and moved to (1, 2, 3) at frame 2 (a linear track from
// the origin at frame 1 to (2, 4, 6) at frame 3): every vertex is 2 from (1, 2, 3), every
// normal is unit and outward, the volume is the mesh's times 8 and positive (outward winding), and the
// ground is a square at its height. A mirroring scale keeps the winding outward.
TEST(ObjExport, MeshesWhereTheFramePutsThem) {
  const std::string base =
      "frames: 1-3\ncamera: {position: [0, -9, 0], look_at: [0, 0, 0]}\nmaterials: {m: {color: [0.1, 0.2, 0.3]}}\nground: {height: -1, material: m}\n"
      "shapes: {ball: {profile: [[0, -1], [0.7071, -0.7071], [1, 0], [0.7071, 0.7071], [0, 1]], segments: 24}}\n"
      "objects:\n  - name: b\n    shape: ball\n    material: m\n"
      "    translation: {interpolation: linear, keys: [{frame: 1, value: [0, 0, 0]}, {frame: 3, value: [2, 4, 6]}]}\n";
  for (const char* scale : {"[2, 2, 2]", "[-2, 2, 2]"}) {
    const SceneDesc scene = loadSceneFromString(base + "    scale: " + scale + "\n", "t.yaml");
    const ObjExport e = exportFrameAsObj(scene, 2, "t.mtl", 50);
    const Obj o = parse(e.obj);
    const TriangleMesh mesh = buildRevolvedMesh(scene.shapes[0]);
    ASSERT_EQ(o.objects, (std::vector<std::string>{"b", "ground"}));
    EXPECT_EQ(o.materials, (std::vector<std::string>{"m", "m"}));
    ASSERT_EQ(o.v.size(), mesh.positions.size() + 4);
    ASSERT_EQ(o.f.size(), mesh.triangles.size() + 2);
    EXPECT_EQ(e.triangles, static_cast<int>(o.f.size()));
    const glm::dvec3 centre(1, 2, 3);
    double volume = 0;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& c = o.f[t];
      glm::dvec3 p[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = o.v[static_cast<size_t>(c[static_cast<size_t>(2 * k)] - 1)];
        const glm::dvec3 n = o.vn[static_cast<size_t>(c[static_cast<size_t>(2 * k + 1)] - 1)];
        // Profile points lie on the unit circle (to 4 digits); facets cut inside it.
        ASSERT_NEAR(glm::length(p[k] - centre), 2.0, 2e-4) << scale;
        ASSERT_NEAR(glm::length(n), 1.0, 1e-6);
        ASSERT_GT(glm::dot(n, p[k] - centre), 0) << "outward normals, " << scale;
      }
      volume += glm::dot(p[0] - centre, glm::cross(p[1] - centre, p[2] - centre)) / 6;
    }
    // The traced mesh's own volume, times |det| = 8, and positive: outward winding.
    EXPECT_NEAR(volume, 8 * meshVolume(mesh), 1e-5 * volume) << "outward winding, " << scale;
    EXPECT_GT(volume, 0);
    for (size_t k = mesh.positions.size(); k < o.v.size(); ++k) {
      EXPECT_EQ(o.v[k].z, -1.0);
      EXPECT_EQ(std::abs(o.v[k].x), 50.0);
    }
    EXPECT_NE(e.mtl.find("newmtl m\nKd 0.1 0.2 0.3\n"), std::string::npos);
  }
}

// An object scaled to zero at the frame is left out (nothing to trace).
TEST(ObjExport, HiddenObjectsAreLeftOut) {
  const SceneDesc scene = loadSceneFromString(
      "camera: {position: [0, -9, 0], look_at: [0, 0, 0]}\nshapes: {c: {profile: [[0, 0], [1, 0], [1, 1], [0, 1]]}}\n"
      "objects: [{name: a, shape: c}, {name: gone, shape: c, scale: [0, 0, 0]}]\n", "t.yaml");
  const Obj o = parse(exportFrameAsObj(scene, 1, "t.mtl").obj);
  EXPECT_EQ(o.objects, (std::vector<std::string>{"a"}));
}
