#pragma once
/// How the camera maps world points onto the image, as OpenEXR's standard attributes
/// say it (ImfStandardAttributes.h): `worldToCamera` into a left-handed camera space
/// (+x right, +y up, +z forward, the camera at the origin) and `worldToNDC` onto the
/// display window ((0, 0) its top-left corner, (1, 1) its bottom-right, y down). Both are
/// Imath's row-vector matrices: p' = p · M, then divided by w.
#include <array>

#include <glm/glm.hpp>

#include "spindle/animation/animation.h"

namespace spindle {

/// A row-vector matrix as Imath stores it: m[row][column].
using RowMatrix = std::array<std::array<double, 4>, 4>;

struct CameraProjection {
  RowMatrix worldToCamera{};
  /// NDC x and y after the divide by w; z becomes 1 / depth (so that it can be inverted).
  RowMatrix worldToNDC{};
};

/// The projection of a pinhole at `camera` onto an image of `aspect` = width / height.
CameraProjection cameraProjection(const CameraState& camera, double aspect);

/// p · M with the divide by w (Imath's Vec3 * M44 multiplication); w ≤ 0 (behind the
/// camera) gives false.
bool projectRow(const RowMatrix& m, const glm::dvec3& p, glm::dvec3& out);

}  // namespace spindle
