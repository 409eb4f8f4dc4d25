#pragma once
/// Triangle meshes of surfaces of revolution, built as docs/conventions.md says: n+1 instances of the
/// profile rotated about z, consecutive instances joined into quads split into triangles.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "spindle/scene/scene.h"

namespace spindle {

/// What a triangle's texture coordinates come from (docs/conventions.md, "Texture
/// coordinates"): u is the hit's sweep angle over the sweep; v runs along the profile
/// segment the triangle spans, from vA at its first end to vB at its second, and the
/// corners marked in `atB` (bit k: corner k) lie on the second end, so a hit's parameter
/// along the segment is the sum of its barycentric weights there. (dr, dz): the
/// segment's run in (r, z). An end cap of a partial sweep has planar coordinates (r, z).
struct TriangleUv {
  float vA = 0, vB = 0;
  float dr = 0, dz = 0;
  std::uint8_t atB = 0;
  std::uint8_t cap = 0;
};

struct TriangleMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::uvec3> triangles;      ///< indices into positions; outward winding
  std::vector<glm::vec3> normals;         ///< shading normals, unit
  std::vector<glm::uvec3> normalIndices;  ///< per triangle corner, into normals
  bool twoSided = false;                  ///< open profiles are shaded on both sides
  std::vector<TriangleUv> triangleUv;     ///< per triangle
  float sweep = 6.2831853f;               ///< the sweep in radians: u = angle / sweep
};

TriangleMesh buildRevolvedMesh(const ShapeDesc& shape);

/// Triangulates a simple polygon (either orientation, concave allowed) by ear clipping.
/// Returns index triples in counter-clockwise order.
std::vector<glm::uvec3> triangulatePolygon(const std::vector<glm::dvec2>& polygon);

/// Signed volume by the divergence theorem (positive for outward winding).
double meshVolume(const TriangleMesh& mesh);

}  // namespace spindle
