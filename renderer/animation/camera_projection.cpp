#include "spindle/animation/camera_projection.h"
#include "spindle/support/constants.h"

#include <cmath>

namespace spindle {

CameraProjection cameraProjection(const CameraState& c, double aspect) {
  CameraProjection p;
  RowMatrix& v = p.worldToCamera;
  const glm::dvec3 axes[3] = {c.right, c.up, c.forward};
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) v[static_cast<size_t>(i)][static_cast<size_t>(j)] = axes[j][i];
    v[3][static_cast<size_t>(j)] = -glm::dot(axes[j], c.position);
  }
  v[3][3] = 1;
  // Camera space to NDC: x = 0.5 + 0.5 xc / (zc tan(fov/2) aspect), y = 0.5 - 0.5 yc / (zc tan(fov/2)).
  const double t = std::tan(c.fovDegrees * kPi / 360);
  RowMatrix proj{};
  proj[0][0] = 0.5 / (t * aspect);
  proj[2][0] = 0.5;
  proj[1][1] = -0.5 / t;
  proj[2][1] = 0.5;
  proj[3][2] = 1;
  proj[2][3] = 1;
  for (size_t i = 0; i < 4; ++i)
    for (size_t j = 0; j < 4; ++j) {
      double s = 0;
      for (size_t k = 0; k < 4; ++k) s += v[i][k] * proj[k][j];
      p.worldToNDC[i][j] = s;
    }
  return p;
}

bool projectRow(const RowMatrix& m, const glm::dvec3& p, glm::dvec3& out) {
  double r[4];
  for (size_t j = 0; j < 4; ++j) r[j] = p.x * m[0][j] + p.y * m[1][j] + p.z * m[2][j] + m[3][j];
  if (!(r[3] > 0)) return false;
  out = glm::dvec3(r[0], r[1], r[2]) / r[3];
  return true;
}

}  // namespace spindle
