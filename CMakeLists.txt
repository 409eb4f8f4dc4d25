cmake_minimum_required(VERSION 3.25)
project(spindle VERSION 0.1.0 LANGUAGES CXX)

# Dependencies: Debian 12 packages (see README.md).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian 12's OpenImageIO config names /usr/include/opencv4 although OIIO works without
# OpenCV installed: drop the path rather than pulling in all of libopencv-dev.
foreach(_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(_dirs OpenImageIO::OpenImageIO ${_prop})
  if(_dirs)
    list(FILTER _dirs EXCLUDE REGEX "opencv4")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${_prop} "${_dirs}")
  endif()
endforeach()
find_package(OpenEXR REQUIRED)
find_package(glm REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Warnings and floating-point rules for our own targets only.
add_library(spindle_flags INTERFACE)
target_compile_features(spindle_flags INTERFACE cxx_std_20)
target_compile_options(spindle_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wno-missing-field-initializers
  -Wno-restrict  # GCC 12 false positives on std::string concatenation
  # Bit-identical frames: no fused multiply-add contraction, no fast-math.
  -ffp-contract=off -fno-fast-math
  # sqrt() may then vectorise; results are the same IEEE values, only errno is not set.
  -fno-math-errno
  # Lets selects in lane loops vectorise; values are unchanged (FP exceptions are not used).
  -fno-trapping-math)

add_library(spindle_core STATIC
  renderer/rotation.cpp
  renderer/interpolation.cpp
  renderer/frame_spec.cpp
  renderer/yaml_document.cpp
  renderer/scene_loader.cpp
  renderer/animation.cpp
  renderer/profile.cpp
  renderer/revolve.cpp
  renderer/json.cpp
  renderer/sampling.cpp
  renderer/embree_accel.cpp
  renderer/shading.cpp
  renderer/packet_tracer.cpp
  renderer/renderer.cpp
  renderer/image_io.cpp
  renderer/atomic_file.cpp
  renderer/output_path.cpp
  renderer/image_diff.cpp
)
target_include_directories(spindle_core PUBLIC include PRIVATE renderer)
target_compile_definitions(spindle_core PUBLIC
  SPINDLE_VERSION="${PROJECT_VERSION}"
  GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
target_link_libraries(spindle_core
  PUBLIC glm::glm
  PRIVATE spindle_flags embree TBB::tbb OpenImageIO::OpenImageIO OpenEXR::OpenEXR yaml-cpp Threads::Threads)

add_executable(spindle
  renderer/cli/main.cpp
  renderer/cli/transforms_command.cpp
  renderer/cli/render_command.cpp
  renderer/cli/progress.cpp
  renderer/cli/signals.cpp
  renderer/cli/diff_command.cpp)
target_include_directories(spindle PRIVATE renderer)
target_link_libraries(spindle PRIVATE spindle_core spindle_flags CLI11::CLI11 TBB::tbb)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
