#pragma once
// What a frame's file says of where it came from: frame, time, samples, seed, scene hash,
// and the camera and shutter at that frame (image/frame_attributes.h writes them).
#include "spindle/image/image_io.h"
#include "spindle/scene/scene.h"

namespace spindle {

FrameMetadata frameMetadata(const SceneDesc& scene, int frame);

/// The part of it that says which frame of which scene it is (frame, time, samples,
/// seed, scene hash), without the camera: what a file on disk is checked against.
FrameMetadata frameStamp(const SceneDesc& scene, int frame);

}  // namespace spindle
