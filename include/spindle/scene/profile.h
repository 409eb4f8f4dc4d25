#pragma once
/// The profile curve of a surface of revolution, in the (r, z) half-plane, sampled into
/// a polyline with exact tangent normals.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "spindle/scene/scene.h"

namespace spindle {

/// One vertex of a sampled profile. Polyline corners appear twice (once per side, each
/// with its segment's normal), so creases stay sharp; smooth curves appear once.
struct ProfileVertex {
  glm::dvec2 p;       ///< (r, z)
  glm::dvec2 normal;  ///< unit (n_r, n_z), pointing outward for closed profiles
  int point;          ///< index of the distinct position (shared between crease copies)
};

struct SampledProfile {
  std::vector<glm::dvec2> points;     ///< distinct positions in curve order
  std::vector<ProfileVertex> strip;   ///< consecutive pairs strip[2i], strip[2i+1] are segments
  bool closed = false;
  /// The profile's first point as the scene gives it (points[firstPoint]), and whether
  /// the points run the other way (a clockwise closed profile, turned): where texture
  /// coordinates' v starts, and which way it runs.
  size_t firstPoint = 0;
  bool reversed = false;
};

/// Samples the profile (Catmull-Rom when `smooth`, with `tolerance` as the chordal error)
/// and orients it so that normals face outward for closed profiles.
SampledProfile sampleProfile(const ShapeDesc& shape);

/// Signed area of a closed polygon in (r, z); positive when counter-clockwise.
double signedArea(const std::vector<glm::dvec2>& polygon);

/// Whether the revolved surface bounds a solid (a closed profile, or one whose ends are
/// on the axis, swept through a full turn), and which way its normals then face: +1
/// outward, -1 inward; 0 for a sheet (an open surface), which has no inside.
int solidOrientation(const ShapeDesc& shape);

/// True when two non-adjacent edges touch or cross: of the polygon through `points`
/// when `closed`, else of the polyline (its ends not joined).
bool selfIntersects(const std::vector<glm::dvec2>& points, bool closed = true);
/// The same answer by testing every pair of edges (the reference of the tests).
bool selfIntersectsByPairs(const std::vector<glm::dvec2>& points, bool closed = true);

/// The chordal tolerance used when a shape gives none: 0.2% of the profile's size.
double defaultTolerance(const ShapeDesc& shape);

/// The number of steps of the sweep, n: `segments` when given, else the count that keeps the chordal
/// error of the widest ring within the shape's tolerance (3 to 4096).
int sweepSegments(const ShapeDesc& shape);

/// The triangles buildRevolvedMesh makes of `shape` (sampled as `profile`), counted
/// before anything is built: two per profile segment per sweep step, and the end caps of
/// a partial sweep of a closed profile. (An upper bound: segments on the axis make fewer.)
std::uint64_t meshTriangles(const ShapeDesc& shape, const SampledProfile& profile);

/// What a mesh takes in memory per triangle, measured on this build: its vertices,
/// normals and indices and Embree's BVH over it (6.8 M triangles took 1.8 GB).
inline constexpr std::uint64_t kBytesPerTriangle = 265;

}  // namespace spindle
