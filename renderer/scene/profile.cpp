#include "spindle/scene/profile.h"

#include <algorithm>
#include <cmath>

#include "spindle/support/constants.h"

namespace spindle {

namespace {

glm::dvec2 rightNormal(const glm::dvec2& d) {
  const double len = glm::length(d);
  return len > 0 ? glm::dvec2(d.y, -d.x) / len : glm::dvec2(1, 0);
}

/// One span of a centripetal Catmull-Rom curve (alpha = 1/2) as a cubic Hermite segment
/// from p1 to p2: no cusps or self-loops within a span, unlike the uniform form.
struct Span {
  glm::dvec2 p1, p2, m1, m2;  // tangents per unit span parameter
  glm::dvec2 at(double t) const {
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * p1 + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * p2 + (t3 - t2) * m2;
  }
  glm::dvec2 derivative(double t) const {
    const double t2 = t * t;
    return (6 * t2 - 6 * t) * p1 + (3 * t2 - 4 * t + 1) * m1 + (-6 * t2 + 6 * t) * p2 + (3 * t2 - 2 * t) * m2;
  }
};

Span centripetalSpan(glm::dvec2 p0, glm::dvec2 p1, glm::dvec2 p2, glm::dvec2 p3) {
  auto knot = [](glm::dvec2 a, glm::dvec2 b) { return std::max(std::sqrt(glm::length(b - a)), 1e-12); };
  const double d0 = knot(p0, p1), d1 = knot(p1, p2), d2 = knot(p2, p3);
  glm::dvec2 m1 = (p1 - p0) / d0 - (p2 - p0) / (d0 + d1) + (p2 - p1) / d1;
  glm::dvec2 m2 = (p2 - p1) / d1 - (p3 - p1) / (d1 + d2) + (p3 - p2) / d2;
  return {p1, p2, m1 * d1, m2 * d1};
}

void subdivide(const Span& s, double t0, double t1, double tol, int depth, std::vector<double>& out) {
  const glm::dvec2 a = s.at(t0), b = s.at(t1);
  const double tm = 0.5 * (t0 + t1);
  const glm::dvec2 m = s.at(tm);
  // Chordal error measured at the middle and the quarter points.
  const double e = std::max({glm::length(m - 0.5 * (a + b)), glm::length(s.at(0.5 * (t0 + tm)) - 0.75 * a - 0.25 * b),
                             glm::length(s.at(0.5 * (tm + t1)) - 0.25 * a - 0.75 * b)});
  if (depth < 14 && (e > tol || depth < 1)) {
    subdivide(s, t0, tm, tol, depth + 1, out);
    subdivide(s, tm, t1, tol, depth + 1, out);
  } else {
    out.push_back(t1);
  }
}

}  // namespace

double signedArea(const std::vector<glm::dvec2>& polygon) {
  double a = 0;
  for (size_t i = 0, n = polygon.size(); i < n; ++i) {
    const glm::dvec2& p = polygon[i];
    const glm::dvec2& q = polygon[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

int solidOrientation(const ShapeDesc& shape) {
  if (shape.sweepDegrees < 360 || shape.profile.size() < 2) return 0;
  if (shape.closed) return 1;  // sampled counter-clockwise: outward
  if (shape.profile.front().x > 0 || shape.profile.back().x > 0) return 0;
  // Ends on the axis: the polygon closed along it; counter-clockwise (right-hand normals
  // outward) when its area is positive.
  const double a = signedArea(shape.profile);
  return a > 0 ? 1 : a < 0 ? -1 : 0;
}

namespace {
double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }
bool onSegment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y);
}
bool segmentsTouch(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && onSegment(c, a, b)) || (d2 == 0 && onSegment(d, a, b)) || (d3 == 0 && onSegment(a, c, d)) ||
         (d4 == 0 && onSegment(b, c, d));
}
}  // namespace

bool selfIntersectsByPairs(const std::vector<glm::dvec2>& points, bool closed) {
  const size_t n = points.size();
  const size_t edges = closed ? n : n - 1;
  if (n < (closed ? 4u : 3u)) return false;
  for (size_t i = 0; i < edges; ++i)
    for (size_t j = i + 2; j < edges; ++j) {
      if (closed && i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      if (segmentsTouch(points[i], points[(i + 1) % n], points[j], points[(j + 1) % n])) return true;
    }
  return false;
}

bool selfIntersects(const std::vector<glm::dvec2>& points, bool closed) {
  const size_t n = points.size();
  const size_t edges = closed ? n : n - 1;
  // Every pair, for the few edges of a written profile; a grid of cells for a sampled
  // smooth one (tens of thousands of edges took the pairs half a minute).
  if (edges < 256) return selfIntersectsByPairs(points, closed);
  glm::dvec2 lo(points[0]), hi(points[0]);
  for (const glm::dvec2& p : points) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const size_t side = static_cast<size_t>(std::ceil(std::sqrt(static_cast<double>(edges))));
  const glm::dvec2 extent = glm::max(hi - lo, glm::dvec2(1e-300));
  auto cellOf = [&](double v, double origin, double size) {
    const double c = std::floor((v - origin) / size * static_cast<double>(side));
    return static_cast<size_t>(std::clamp(c, 0.0, static_cast<double>(side - 1)));
  };
  std::vector<std::vector<size_t>> cells(side * side);
  std::vector<glm::dvec2> boxLo(edges), boxHi(edges);
  for (size_t e = 0; e < edges; ++e) {
    const glm::dvec2 a = points[e], b = points[(e + 1) % n];
    boxLo[e] = glm::min(a, b), boxHi[e] = glm::max(a, b);
    for (size_t y = cellOf(boxLo[e].y, lo.y, extent.y); y <= cellOf(boxHi[e].y, lo.y, extent.y); ++y)
      for (size_t x = cellOf(boxLo[e].x, lo.x, extent.x); x <= cellOf(boxHi[e].x, lo.x, extent.x); ++x) cells[y * side + x].push_back(e);
  }
  for (size_t cell = 0; cell < cells.size(); ++cell) {
    const std::vector<size_t>& in = cells[cell];
    for (size_t p = 0; p < in.size(); ++p)
      for (size_t q = p + 1; q < in.size(); ++q) {
        const size_t i = std::min(in[p], in[q]), j = std::max(in[p], in[q]);
        if (j == i + 1 || (closed && i == 0 && j == n - 1)) continue;  // neighbours share an end
        // Each pair once: in the cell that holds the low corner of their boxes' overlap.
        const glm::dvec2 corner = glm::max(boxLo[i], boxLo[j]);
        if (corner.x > std::min(boxHi[i].x, boxHi[j].x) || corner.y > std::min(boxHi[i].y, boxHi[j].y)) continue;
        if (cellOf(corner.y, lo.y, extent.y) * side + cellOf(corner.x, lo.x, extent.x) != cell) continue;
        if (segmentsTouch(points[i], points[(i + 1) % n], points[j], points[(j + 1) % n])) return true;
      }
  }
  return false;
}

double defaultTolerance(const ShapeDesc& shape) {
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const auto& p : shape.profile) lo = glm::min(lo, p), hi = glm::max(hi, p);
  // The revolved size spans r from -max to +max: use the larger of that and z's range.
  const double size = std::max(2 * hi.x, hi.y - lo.y);
  return std::max(size, 1e-9) * 0.002;
}

int sweepSegments(const ShapeDesc& shape) {
  if (shape.segments > 0) return shape.segments;
  double rmax = 0;
  for (const auto& p : shape.profile) rmax = std::max(rmax, p.x);
  const double sweep = shape.sweepDegrees * kPi / 180;
  const double tol = shape.tolerance > 0 ? shape.tolerance : defaultTolerance(shape);
  // A chord of angle a on radius r deviates r (1 - cos(a/2)) from the circle.
  const double a = rmax > tol ? 2 * std::acos(1 - tol / rmax) : sweep;
  const int minimum = std::max(3, static_cast<int>(std::ceil(12 * shape.sweepDegrees / 360)));
  // A tolerance under double's resolution of the radius (1e-17 of it) makes a = 0: the
  // most segments, not a conversion of infinity (undefined, which came out as the fewest).
  if (!(a > 0)) return 4096;
  return static_cast<int>(std::clamp(std::ceil(sweep / a), static_cast<double>(minimum), 4096.0));
}

std::uint64_t meshTriangles(const ShapeDesc& shape, const SampledProfile& profile) {
  const auto steps = static_cast<std::uint64_t>(sweepSegments(shape));
  const std::uint64_t strips = profile.strip.size() / 2;
  // Each cap: the profile polygon ear-clipped into (points - 2) triangles.
  const std::uint64_t caps = shape.closed && shape.sweepDegrees < 360 && profile.points.size() >= 3 ? 2 * (profile.points.size() - 2) : 0;
  return 2 * strips * steps + caps;
}

SampledProfile sampleProfile(const ShapeDesc& shape) {
  SampledProfile out;
  out.closed = shape.closed;
  std::vector<glm::dvec2> pts = shape.profile;
  // Closed profiles run counter-clockwise in (r, z), so the right-hand normal is outward.
  out.reversed = shape.closed && signedArea(pts) < 0;
  if (out.reversed) std::reverse(pts.begin(), pts.end());
  const size_t n = pts.size();

  if (!shape.smooth) {
    out.points = pts;
    out.firstPoint = out.reversed ? n - 1 : 0;
    const size_t segments = shape.closed ? n : n - 1;
    for (size_t i = 0; i < segments; ++i) {
      const size_t j = (i + 1) % n;
      const glm::dvec2 normal = rightNormal(pts[j] - pts[i]);
      out.strip.push_back({pts[i], normal, static_cast<int>(i)});
      out.strip.push_back({pts[j], normal, static_cast<int>(j)});
    }
    return out;
  }

  const double tol = shape.tolerance > 0 ? shape.tolerance : defaultTolerance(shape);
  auto point = [&](long i) -> glm::dvec2 {
    if (shape.closed) return pts[static_cast<size_t>((i % static_cast<long>(n) + static_cast<long>(n)) % static_cast<long>(n))];
    if (i < 0) return 2.0 * pts[0] - pts[1];  // phantom end points by reflection
    if (i >= static_cast<long>(n)) return 2.0 * pts[n - 1] - pts[n - 2];
    return pts[static_cast<size_t>(i)];
  };
  const long spans = shape.closed ? static_cast<long>(n) : static_cast<long>(n) - 1;
  std::vector<glm::dvec2> positions, normals;
  for (long i = 0; i < spans; ++i) {
    if (out.reversed && i == static_cast<long>(n) - 1) out.firstPoint = positions.size();  // (span i starts at pts[i])
    const Span s = centripetalSpan(point(i - 1), point(i), point(i + 1), point(i + 2));
    std::vector<double> ts;
    subdivide(s, 0, 1, tol, 0, ts);
    if (i == 0) {
      positions.push_back(s.p1);
      normals.push_back(rightNormal(s.derivative(0)));
    }
    for (double t : ts) {
      const bool last = t == 1.0 && shape.closed && i == spans - 1;
      if (last) break;  // the closed curve's end is its start
      positions.push_back(t == 1.0 ? s.p2 : s.at(t));
      normals.push_back(rightNormal(s.derivative(t)));
    }
  }
  out.points = positions;
  const size_t m = positions.size();
  const size_t segments = shape.closed ? m : m - 1;
  for (size_t i = 0; i < segments; ++i) {
    const size_t j = (i + 1) % m;
    out.strip.push_back({positions[i], normals[i], static_cast<int>(i)});
    out.strip.push_back({positions[j], normals[j], static_cast<int>(j)});
  }
  return out;
}

}  // namespace spindle
