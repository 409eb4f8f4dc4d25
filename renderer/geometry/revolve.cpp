#include <algorithm>
#include <cmath>

#include "spindle/geometry/mesh.h"
#include "spindle/scene/profile.h"
#include "spindle/support/constants.h"

namespace spindle {

namespace {
}

std::vector<glm::uvec3> triangulatePolygon(const std::vector<glm::dvec2>& polygon) {
  std::vector<glm::uvec3> tris;
  std::vector<unsigned> idx(polygon.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<unsigned>(i);
  if (signedArea(polygon) < 0) std::reverse(idx.begin(), idx.end());
  auto cross = [&](unsigned a, unsigned b, unsigned c) {
    const glm::dvec2 u = polygon[b] - polygon[a], v = polygon[c] - polygon[a];
    return u.x * v.y - u.y * v.x;
  };
  auto inside = [&](unsigned p, unsigned a, unsigned b, unsigned c) {
    return cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0;
  };
  while (idx.size() > 3) {
    const size_t n = idx.size();
    size_t ear = n;
    for (size_t i = 0; i < n && ear == n; ++i) {
      const unsigned a = idx[(i + n - 1) % n], b = idx[i], c = idx[(i + 1) % n];
      if (cross(a, b, c) <= 0) continue;  // reflex or flat corner
      bool empty = true;
      for (size_t j = 0; j < n && empty; ++j) {
        const unsigned p = idx[j];
        if (p == a || p == b || p == c) continue;
        if (polygon[p] == polygon[a] || polygon[p] == polygon[b] || polygon[p] == polygon[c]) continue;
        empty = !inside(p, a, b, c);
      }
      if (empty) ear = i;
    }
    if (ear == n) {
      // Only collinear corners left (no ear with area): drop the flattest one.
      ear = 0;
      double best = 1e300;
      for (size_t i = 0; i < n; ++i) {
        const double c = std::abs(cross(idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]));
        if (c < best) best = c, ear = i;
      }
      idx.erase(idx.begin() + static_cast<long>(ear));
      continue;
    }
    tris.push_back({idx[(ear + n - 1) % n], idx[ear], idx[(ear + 1) % n]});
    idx.erase(idx.begin() + static_cast<long>(ear));
  }
  if (idx.size() == 3 && cross(idx[0], idx[1], idx[2]) > 0) tris.push_back({idx[0], idx[1], idx[2]});
  return tris;
}

TriangleMesh buildRevolvedMesh(const ShapeDesc& shape) {
  const SampledProfile profile = sampleProfile(shape);
  const int n = sweepSegments(shape);
  const bool fullTurn = shape.sweepDegrees >= 360;
  const int rings = fullTurn ? n : n + 1;  // a full turn shares instance n with instance 0
  const double sweep = shape.sweepDegrees * kPi / 180;
  // Exact angles: instance j is the profile rotated by sweep·j/n.
  std::vector<double> cosA(n + 1), sinA(n + 1);
  for (int j = 0; j <= n; ++j) {
    const double a = sweep * j / n;
    cosA[j] = std::cos(a);
    sinA[j] = std::sin(a);
  }
  auto ring = [&](int j) { return fullTurn ? j % n : j; };

  TriangleMesh mesh;
  mesh.twoSided = !shape.closed;
  // Room for all of it at once: growing by doubling would touch (and page-fault) twice
  // the memory, a cost a one-frame farm task pays in full.
  const size_t strips = profile.strip.size() / 2;
  mesh.positions.reserve(profile.points.size() * static_cast<size_t>(rings));
  mesh.normals.reserve(profile.strip.size() * static_cast<size_t>(rings) + 2);
  const size_t capTriangles = shape.closed && !fullTurn ? 2 * profile.points.size() : 0;
  mesh.triangles.reserve(2 * strips * static_cast<size_t>(n) + capTriangles);
  mesh.normalIndices.reserve(2 * strips * static_cast<size_t>(n) + capTriangles);
  // Positions: one per (distinct profile point, ring); a point on the axis is one vertex.
  const double axisEps = 1e-12;
  std::vector<unsigned> firstIndex(profile.points.size());
  for (size_t k = 0; k < profile.points.size(); ++k) {
    const glm::dvec2 p = profile.points[k];
    firstIndex[k] = static_cast<unsigned>(mesh.positions.size());
    if (p.x <= axisEps) {
      mesh.positions.emplace_back(0.0f, 0.0f, static_cast<float>(p.y));
      continue;
    }
    for (int j = 0; j < rings; ++j)
      mesh.positions.emplace_back(static_cast<float>(p.x * cosA[j]), static_cast<float>(p.x * sinA[j]), static_cast<float>(p.y));
  }
  auto onAxis = [&](int k) { return profile.points[k].x <= axisEps; };
  auto position = [&](int k, int j) { return onAxis(k) ? firstIndex[k] : firstIndex[k] + static_cast<unsigned>(ring(j)); };

  // Shading normals: one per (strip vertex, ring), the profile normal revolved.
  const unsigned normalRings = static_cast<unsigned>(rings);
  for (const ProfileVertex& v : profile.strip)
    for (int j = 0; j < rings; ++j)
      mesh.normals.push_back(glm::normalize(glm::vec3(static_cast<float>(v.normal.x * cosA[j]),
                                                      static_cast<float>(v.normal.x * sinA[j]),
                                                      static_cast<float>(v.normal.y))));
  auto normal = [&](size_t s, int j) { return static_cast<unsigned>(s) * normalRings + static_cast<unsigned>(ring(j)); };

  // Texture coordinates' v: arc length along the profile from the scene's first point,
  // over the profile's length, in the scene's direction (a closed profile's last segment
  // ends at v = 1).
  mesh.sweep = static_cast<float>(sweep);
  std::vector<double> arcAt(profile.strip.size() / 2 + 1, 0.0);  // arc length at each segment's start
  for (size_t s = 0; s + 1 < profile.strip.size(); s += 2)
    arcAt[s / 2 + 1] = arcAt[s / 2] + glm::length(profile.strip[s + 1].p - profile.strip[s].p);
  const double length = arcAt.back();
  double arcFirst = 0;
  for (size_t s = 0; s + 1 < profile.strip.size(); s += 2)
    if (static_cast<size_t>(profile.strip[s].point) == profile.firstPoint) arcFirst = arcAt[s / 2];
  auto wrapArc = [&](double a) {
    const double r = std::fmod(a, length);
    return r < 0 ? r + length : r;
  };
  mesh.triangleUv.reserve(2 * strips * static_cast<size_t>(n) + capTriangles);
  for (size_t s = 0; s + 1 < profile.strip.size(); s += 2) {
    const int ka = profile.strip[s].point, kb = profile.strip[s + 1].point;
    if (onAxis(ka) && onAxis(kb)) continue;  // a segment along the axis sweeps no area
    TriangleUv uv;
    const double run = arcAt[s / 2 + 1] - arcAt[s / 2];
    double vA, vB;
    if (!(length > 0)) vA = vB = 0;
    else if (!profile.reversed) vA = wrapArc(arcAt[s / 2] - arcFirst) / length, vB = vA + run / length;
    else vB = wrapArc(arcFirst - arcAt[s / 2 + 1]) / length, vA = vB + run / length;
    uv.vA = static_cast<float>(vA), uv.vB = static_cast<float>(vB);
    uv.dr = static_cast<float>(profile.strip[s + 1].p.x - profile.strip[s].p.x);
    uv.dz = static_cast<float>(profile.strip[s + 1].p.y - profile.strip[s].p.y);
    for (int j = 0; j < n; ++j) {
      const unsigned a0 = position(ka, j), a1 = position(ka, j + 1), b0 = position(kb, j), b1 = position(kb, j + 1);
      const unsigned na0 = normal(s, j), na1 = normal(s, j + 1), nb0 = normal(s + 1, j), nb1 = normal(s + 1, j + 1);
      // (a0, a1, b1) and (a0, b1, b0): ∂φ × ∂s points outward for a counter-clockwise profile.
      if (!onAxis(ka)) {
        mesh.triangles.push_back({a0, a1, b1});
        mesh.normalIndices.push_back({na0, na1, nb1});
        uv.atB = 4;
        mesh.triangleUv.push_back(uv);
      }
      if (!onAxis(kb)) {
        mesh.triangles.push_back({a0, b1, b0});
        mesh.normalIndices.push_back({na0, nb1, nb0});
        uv.atB = 6;
        mesh.triangleUv.push_back(uv);
      }
    }
  }

  // End caps close a partial sweep of a closed profile.
  if (shape.closed && !fullTurn) {
    const auto tris = triangulatePolygon(profile.points);
    const unsigned startNormal = static_cast<unsigned>(mesh.normals.size());
    mesh.normals.emplace_back(0.0f, -1.0f, 0.0f);  // facing -φ at φ = 0
    mesh.normals.emplace_back(static_cast<float>(-sinA[n]), static_cast<float>(cosA[n]), 0.0f);
    for (const auto& t : tris) {
      mesh.triangles.push_back({position(t.x, 0), position(t.y, 0), position(t.z, 0)});
      mesh.normalIndices.push_back(glm::uvec3(startNormal));
      mesh.triangles.push_back({position(t.x, n), position(t.z, n), position(t.y, n)});
      mesh.normalIndices.push_back(glm::uvec3(startNormal + 1));
      TriangleUv cap;
      cap.cap = 1;
      mesh.triangleUv.push_back(cap), mesh.triangleUv.push_back(cap);
    }
  }
  return mesh;
}

double meshVolume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a = mesh.positions[t.x], b = mesh.positions[t.y], c = mesh.positions[t.z];
    v += glm::dot(a, glm::cross(b, c));
  }
  return v / 6;
}

}  // namespace spindle
