#pragma once
// What a frame's file says of where it came from: frame, time, samples, seed, scene hash,
// and the camera and shutter at that frame (image/frame_attributes.h writes them).
#include "spindle/image/image_io.h"
#include "spindle/scene/scene.h"

namespace spindle {

FrameMetadata frameMetadata(const SceneDesc& scene, int frame);

}  // namespace spindle
