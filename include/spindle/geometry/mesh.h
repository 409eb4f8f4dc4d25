#pragma once
/// Triangle meshes of surfaces of revolution, built as docs/conventions.md says: n+1 instances of the
/// profile rotated about z, consecutive instances joined into quads split into triangles.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "spindle/scene/scene.h"

namespace spindle {

struct TriangleMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::uvec3> triangles;      ///< indices into positions; outward winding
  std::vector<glm::vec3> normals;         ///< shading normals, unit
  std::vector<glm::uvec3> normalIndices;  ///< per triangle corner, into normals
  bool twoSided = false;                  ///< open profiles are shaded on both sides
};

TriangleMesh buildRevolvedMesh(const ShapeDesc& shape);

/// Triangulates a simple polygon (either orientation, concave allowed) by ear clipping.
/// Returns index triples in counter-clockwise order.
std::vector<glm::uvec3> triangulatePolygon(const std::vector<glm::dvec2>& polygon);

/// Signed volume by the divergence theorem (positive for outward winding).
double meshVolume(const TriangleMesh& mesh);

}  // namespace spindle
