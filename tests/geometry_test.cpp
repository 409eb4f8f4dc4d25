// Surfaces of revolution: counts, seams, caps, normals, and Pappus' theorem.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "spindle/support/constants.h"

#include "spindle/geometry/mesh.h"
#include "spindle/scene/profile.h"

using namespace spindle;

namespace {

ShapeDesc diamond(int segments, double sweep = 360) {
  ShapeDesc s;
  s.profile = {{1, 2}, {2, 1}, {3, 2}, {2, 3}};  // the diamond P1..P4 (docs/conventions.md)
  s.closed = true;
  s.segments = segments;
  s.sweepDegrees = sweep;
  return s;
}

/// Every undirected edge of a closed surface is shared by exactly two triangles, once in
/// each direction when the winding is consistent.
void expectWatertight(const TriangleMesh& m) {
  std::map<std::pair<unsigned, unsigned>, int> directed;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) directed[{t[e], t[(e + 1) % 3]}]++;
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1) << "edge used twice in one direction";
    EXPECT_EQ(directed.count({edge.second, edge.first}), 1u) << "open edge " << edge.first << "-" << edge.second;
  }
}
}  // namespace

// n segments of a 4-point closed profile, full turn: 4 n vertices (instance n is instance
// 0), 4 quads per segment = 8 n triangles.
TEST(Revolve, CountsAndSeamSharing) {
  const TriangleMesh m = buildRevolvedMesh(diamond(16));
  EXPECT_EQ(m.positions.size(), 4u * 16);
  EXPECT_EQ(m.triangles.size(), 8u * 16);
  expectWatertight(m);
}

// Instance j is the profile rotated by sweep·j/n (docs/conventions.md): the vertex of
// P2 = (2, 0, 1) at j = 4 of 16 lies at 90°.
TEST(Revolve, InstancesAreRotatedProfiles) {
  const TriangleMesh m = buildRevolvedMesh(diamond(16));
  const glm::vec3 p = m.positions[1 * 16 + 4];
  EXPECT_NEAR(p.x, 0, 1e-6);
  EXPECT_NEAR(p.y, 2, 1e-6);
  EXPECT_NEAR(p.z, 1, 1e-6);
}

// Pappus: volume = 2π · r̄ · area = 2π · 2 · 2 = 8π for the diamond torus. The inscribed
// n-gon ring loses the factor sin(2π/n) / (2π/n).
TEST(Revolve, VolumeMatchesPappus) {
  for (int n : {8, 64, 256}) {
    const double v = meshVolume(buildRevolvedMesh(diamond(n)));
    const double expected = 8 * kPi * std::sin(2 * kPi / n) / (2 * kPi / n);
    EXPECT_NEAR(v, expected, 1e-4 * expected) << n;
  }
  EXPECT_NEAR(meshVolume(buildRevolvedMesh(diamond(1024))), 8 * kPi, 1e-3 * 8 * kPi);
}

// Either orientation of the written profile gives outward faces (positive volume).
TEST(Revolve, OutwardForEitherWinding) {
  ShapeDesc cw = diamond(32);
  std::reverse(cw.profile.begin(), cw.profile.end());
  EXPECT_GT(meshVolume(buildRevolvedMesh(cw)), 0);
  EXPECT_NEAR(meshVolume(buildRevolvedMesh(cw)), meshVolume(buildRevolvedMesh(diamond(32))), 1e-9);
}

// Shading normals point away from the ring's centre line (r = 2, z = 2) of the torus.
TEST(Revolve, NormalsOutward) {
  const TriangleMesh m = buildRevolvedMesh(diamond(32));
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const glm::vec3 p = m.positions[m.triangles[t][c]];
      const glm::vec3 n = m.normals[m.normalIndices[t][c]];
      const float r = std::hypot(p.x, p.y);
      const glm::vec3 centre(p.x / r * 2, p.y / r * 2, 2);
      EXPECT_GT(glm::dot(n, p - centre), 0);
      EXPECT_NEAR(glm::length(n), 1, 1e-5);
    }
}

// A 270° sweep with caps is still closed: watertight, volume 3/4 of the full turn.
TEST(Revolve, PartialSweepCapsAreClosed) {
  const TriangleMesh m = buildRevolvedMesh(diamond(48, 270));
  expectWatertight(m);
  EXPECT_EQ(m.positions.size(), 4u * 49);
  const double full = 8 * kPi * std::sin(2 * kPi / 64) / (2 * kPi / 64);  // same angular step as 48 of 270°
  EXPECT_NEAR(meshVolume(m), 0.75 * full, 1e-4);
}

// Points on the axis make no degenerate triangles: a sphere from a semicircle.
TEST(Revolve, AxisPointsMakeNoDegenerateTriangles) {
  ShapeDesc s;
  for (int i = 0; i <= 16; ++i) {
    const double a = -kPi / 2 + kPi * i / 16;
    s.profile.push_back({std::abs(std::cos(a)) < 1e-12 ? 0.0 : std::cos(a), std::sin(a)});
  }
  s.closed = true;
  s.segments = 32;
  const TriangleMesh m = buildRevolvedMesh(s);
  for (const auto& t : m.triangles) {
    const glm::vec3 a = m.positions[t.x], b = m.positions[t.y], c = m.positions[t.z];
    EXPECT_GT(glm::length(glm::cross(b - a, c - a)), 1e-6);
  }
  expectWatertight(m);
  EXPECT_NEAR(meshVolume(m), 4.0 / 3 * kPi, 0.05 * 4.0 / 3 * kPi);
}

// Concave end caps triangulate with the polygon's exact area.
TEST(Revolve, ConcaveCapTriangulation) {
  const std::vector<glm::dvec2> l = {{1, 0}, {3, 0}, {3, 1}, {2, 1}, {2, 3}, {1, 3}};
  const auto tris = triangulatePolygon(l);
  EXPECT_EQ(tris.size(), 4u);
  double area = 0;
  for (const auto& t : tris) area += std::abs(signedArea({l[t.x], l[t.y], l[t.z]}));
  EXPECT_NEAR(area, std::abs(signedArea(l)), 1e-12);
  ShapeDesc s;
  s.profile = l;
  s.closed = true;
  s.segments = 20;
  s.sweepDegrees = 180;
  expectWatertight(buildRevolvedMesh(s));
}

// A smooth profile passes through its points and its normals are perpendicular to
// the curve; segments default from the tolerance.
TEST(Revolve, SmoothProfile) {
  ShapeDesc s;
  s.profile = {{0.6, 0}, {1.0, 0.8}, {0.5, 1.6}, {0.8, 2.4}};
  s.smooth = true;
  const SampledProfile p = sampleProfile(s);
  EXPECT_GT(p.points.size(), 10u);
  EXPECT_EQ(p.points.front(), s.profile.front());
  EXPECT_EQ(p.points.back(), s.profile.back());
  for (size_t i = 0; i + 1 < p.strip.size(); i += 2) {
    const glm::dvec2 d = glm::normalize(p.strip[i + 1].p - p.strip[i].p);
    EXPECT_LT(std::abs(glm::dot(d, p.strip[i].normal)), 0.2);
  }
  EXPECT_GE(sweepSegments(s), 12);
  const TriangleMesh m = buildRevolvedMesh(s);
  EXPECT_TRUE(m.twoSided);
}

// The loader's budget counts triangles before anything is built: meshTriangles is the
// count buildRevolvedMesh makes, or a little more where a cap's flat corners are dropped.
TEST(Revolve, TriangleEstimateIsTheCountBuilt) {
  struct Case {
    std::vector<glm::dvec2> profile;
    bool closed, smooth;
    double sweep;
    int segments;
  };
  const Case cases[] = {{{{1, 2}, {2, 1}, {3, 2}, {2, 3}}, true, false, 360, 16},
                        {{{1, 0}, {2, 1}, {1, 2}}, true, false, 270, 10},
                        {{{0.6, 0}, {1.0, 0.8}, {0.5, 1.6}, {0.8, 2.4}}, false, true, 360, 0},
                        {{{0.6, 0}, {1.0, 0.8}, {0.5, 1.6}, {0.8, 2.4}}, true, true, 120, 0},
                        {{{1, 0}, {1, 1}}, false, false, 90, 1}};
  for (const Case& c : cases) {
    ShapeDesc s;
    s.profile = c.profile, s.closed = c.closed, s.smooth = c.smooth, s.sweepDegrees = c.sweep, s.segments = c.segments;
    const SampledProfile sampled = sampleProfile(s);
    const std::uint64_t estimate = meshTriangles(s, sampled), built = buildRevolvedMesh(s).triangles.size();
    // Exact but for the caps, where ear clipping drops corners that are flat to rounding.
    const bool caps = c.closed && c.sweep < 360;
    EXPECT_GE(estimate, built) << c.profile.size() << " points, sweep " << c.sweep;
    EXPECT_LE(estimate - built, caps ? 2 * sampled.points.size() : 0) << c.profile.size() << " points, sweep " << c.sweep;
  }
}

// The loader's crossing check on sampled smooth profiles: a grid of cells, the same answer
// as testing every pair of edges, on random polylines that cross and long ones that do not.
TEST(Profile, SelfIntersectsAgreesWithEveryPair) {
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  int crossing = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const size_t n = 260 + static_cast<size_t>(uniform() * 400);
    std::vector<glm::dvec2> points;
    // A spiral (no crossing) with a few random jumps (often crossing).
    for (size_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(n) * 12.0;
      glm::dvec2 p(1 + t * std::cos(t), 1 + t * std::sin(t));
      if (trial % 3 == 0 && uniform() < 0.01) p = glm::dvec2(uniform() * 20 - 10, uniform() * 20 - 10);
      points.push_back(p);
    }
    for (bool closed : {false, true}) {
      const bool expected = selfIntersectsByPairs(points, closed);
      EXPECT_EQ(selfIntersects(points, closed), expected) << "trial " << trial << (closed ? " closed" : " open");
      crossing += expected;
    }
  }
  EXPECT_GT(crossing, 5);   // both answers met
  EXPECT_LT(crossing, 115);
  // Collinear overlaps and a touch at a vertex count, as in every-pair testing.
  std::vector<glm::dvec2> line;
  for (int k = 0; k < 300; ++k) line.emplace_back(k, 0);
  line.emplace_back(150.5, 0);  // back along the line: overlaps an earlier edge
  EXPECT_TRUE(selfIntersects(line, false));
  EXPECT_EQ(selfIntersects(line, false), selfIntersectsByPairs(line, false));
}
