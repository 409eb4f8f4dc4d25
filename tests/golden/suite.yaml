# The project's golden images: the first, middle and last frames of every scene in
# scenes/, small (160x90, 4 samples), compared with the references here by
# `spindle suite` (README.md, "Regression suites"). A warning fails the test (ctest sees
# exit 1). `spindle suite tests/golden/suite.yaml --update` (or SPINDLE_UPDATE_GOLDEN=1
# ctest -R golden) rewrites the references that differ and removes those no test has:
# review the new images in the commit. golden_test.sh checks that every scene in scenes/
# has a test here; tests/cli/suite_test.sh tests the command itself.
#
# On the machine that made the references the frames are bit-identical; elsewhere
# (another ISA, compiler or library build) a few edge pixels may move. A value fails
# beyond 0.05 (linear), an image when more than 0.2% of its pixels do or any value is off
# by more than 0.5; warnings from 0.005 on more than 1% of the pixels.
references: .
resolution: [160, 90]
samples: 4
thresholds: {fail: 0.05, failpercent: 0.2, hardfail: 0.5, warn: 0.005, warnpercent: 1}
tests:
  - {scene: ../../scenes/camera_flyaround.yaml, frames: "1,24,48"}
  - {scene: ../../scenes/gimbal_lock.yaml, frames: "1,24,48"}
  - {scene: ../../scenes/global_illumination.yaml, frames: "1,12,24"}
  - {scene: ../../scenes/materials.yaml, frames: "1,12,24"}
  - {scene: ../../scenes/motion_blur.yaml, frames: "1,12,24"}
  - {scene: ../../scenes/partial_sweep.yaml, frames: "1,24,48"}
  - {scene: ../../scenes/reflections.yaml, frames: "1,24,48"}
  - {scene: ../../scenes/seed_torus.yaml, frames: "1,24,48"}
  - {scene: ../../scenes/textures.yaml, frames: "1,24,48"}
