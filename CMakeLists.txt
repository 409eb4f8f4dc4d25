cmake_minimum_required(VERSION 3.25)
project(spindle VERSION 0.1.0 LANGUAGES CXX)

# Dependencies: Debian 12 packages (see README.md).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
# OpenImageIO and libdeflate through pkg-config: Debian 12's OpenImageIO CMake config
# fails unless openimageio-tools is installed (it checks for /usr/bin/iconvert), and
# names OpenCV's headers, which OIIO's own headers do not need.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(glm REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Warnings and floating-point rules for our own targets only.
option(SPINDLE_WERROR "Warnings are errors (CI)" OFF)
option(SPINDLE_FUZZ "Build the libFuzzer targets (clang; the sanitizer preset)" OFF)

add_library(spindle_flags INTERFACE)
target_compile_features(spindle_flags INTERFACE cxx_std_20)
target_compile_options(spindle_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wno-missing-field-initializers
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>  # GCC 12 false positives on std::string concatenation
  # Bit-identical frames: no fused multiply-add contraction, no fast-math.
  -ffp-contract=off -fno-fast-math
  # sqrt() may then vectorise; results are the same IEEE values, only errno is not set.
  -fno-math-errno
  # Lets selects in lane loops vectorise; values are unchanged (FP exceptions are not used).
  -fno-trapping-math
  $<$<BOOL:${SPINDLE_WERROR}>:-Werror>)

add_library(spindle_core STATIC
  renderer/animation/rotation.cpp
  renderer/animation/interpolation.cpp
  renderer/scene/frame_spec.cpp
  renderer/scene/yaml_document.cpp
  renderer/scene/typed_yaml.cpp
  renderer/scene/schema/tracks.cpp
  renderer/scene/schema/render_settings.cpp
  renderer/scene/schema/camera.cpp
  renderer/scene/schema/lights.cpp
  renderer/scene/schema/materials.cpp
  renderer/scene/schema/shapes.cpp
  renderer/scene/schema/objects.cpp
  renderer/scene/schema/world.cpp
  renderer/scene/schema/scene_reader.cpp
  renderer/scene/scene_loader.cpp
  renderer/scene/scene_check.cpp
  renderer/animation/animation.cpp
  renderer/animation/motion.cpp
  renderer/animation/camera_projection.cpp
  renderer/geometry/profile.cpp
  renderer/geometry/revolve.cpp
  renderer/geometry/obj_export.cpp
  renderer/support/json.cpp
  renderer/support/process_heap.cpp
  renderer/trace/sampling.cpp
  renderer/trace/embree_accel.cpp
  renderer/trace/shading.cpp
  renderer/trace/packet_tracer.cpp
  renderer/trace/surface_decode.cpp
  renderer/trace/path_tracer.cpp
  renderer/trace/cpu_features.cpp
  renderer/trace/shading_isa.cpp
  renderer/image/row_progress.cpp
  renderer/image/pixel_plane.cpp
  renderer/trace/ray_capture.cpp
  renderer/trace/renderer.cpp
  renderer/image/frame_attributes.cpp
  renderer/image/deflate.cpp
  renderer/image/half_float.cpp
  renderer/image/exr_file.cpp
  renderer/image/srgb8.cpp
  renderer/image/png_file.cpp
  renderer/image/image_io.cpp
  renderer/image/module_loader.cpp
  renderer/image/image_diff.cpp
  renderer/sequence/atomic_file.cpp
  renderer/sequence/output_path.cpp
  renderer/sequence/sequence_plan.cpp
  renderer/sequence/frame_order.cpp
  renderer/sequence/sequence_run.cpp
  renderer/sequence/stats_file.cpp
  renderer/sequence/frame_metadata.cpp
  renderer/scene/path_map.cpp
  renderer/preview/preview.cpp
  renderer/preview/ffmpeg_movie.cpp
)
set(SPINDLE_CORE_DEFINITIONS SPINDLE_VERSION="${PROJECT_VERSION}" GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
target_include_directories(spindle_core PUBLIC include PRIVATE renderer)
target_compile_definitions(spindle_core PUBLIC ${SPINDLE_CORE_DEFINITIONS})

# The shading kernels once more for wider x86-64 levels, chosen at run time by
# renderer/trace/shading_isa.cpp (the baseline build above runs everywhere). Same source, same
# floating-point rules, so the same bits; tests/kernel_symbols.sh checks that these
# objects define nothing the linker could share with the baseline code.
set(SPINDLE_KERNEL_OBJECTS "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  include(CheckCXXCompilerFlag)
  foreach(_kernel "avx2;x86-64-v3" "avx512;x86-64-v4")
    list(GET _kernel 0 _isa)
    list(GET _kernel 1 _march)
    string(MAKE_C_IDENTIFIER "SPINDLE_CAN_${_march}" _can)
    check_cxx_compiler_flag(-march=${_march} ${_can})
    if(${_can})
      add_library(spindle_kernel_${_isa} OBJECT renderer/trace/packet_tracer.cpp renderer/trace/surface_decode.cpp
                  renderer/trace/path_tracer.cpp)
      target_include_directories(spindle_kernel_${_isa} PRIVATE include renderer)
      target_compile_definitions(spindle_kernel_${_isa} PRIVATE ${SPINDLE_CORE_DEFINITIONS} SPINDLE_KERNEL_NS=kernel_${_isa})
      # Optimised in Debug too: unoptimised code would emit inline functions and templates
      # as weak symbols that the baseline code could end up calling.
      target_compile_options(spindle_kernel_${_isa} PRIVATE -march=${_march} -mtune=generic $<$<CONFIG:Debug>:-O2>)
      target_link_libraries(spindle_kernel_${_isa} PRIVATE spindle_flags glm::glm)
      target_sources(spindle_core PRIVATE $<TARGET_OBJECTS:spindle_kernel_${_isa}>)
      string(TOUPPER ${_isa} _ISA)
      target_compile_definitions(spindle_core PRIVATE SPINDLE_HAVE_KERNEL_${_ISA})
      list(APPEND SPINDLE_KERNEL_OBJECTS $<TARGET_OBJECTS:spindle_kernel_${_isa}>)
    endif()
  endforeach()
endif()
# Frames are written with OpenEXR's Core (C) library and libpng; Imath only for its
# (header-only) half conversion.
target_include_directories(spindle_core PRIVATE $<TARGET_PROPERTY:Imath::Imath,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(spindle_core
  PUBLIC glm::glm
  PRIVATE spindle_flags embree TBB::tbb OpenEXR::OpenEXRCore PNG::PNG PkgConfig::DEFLATE yaml-cpp Threads::Threads
          ${CMAKE_DL_LIBS})

# Modules (renderer/image/module_loader.h): libraries that are costly to load, in shared objects
# beside the executable that it loads only when a command needs them.
#   spindle-oiio.so     OpenImageIO (~260 shared libraries, 0.3 s): reading and comparing images
#   spindle-exr-dwa.so  OpenEXR's C++ library (2.3 ms): DWAA/DWAB frames
function(spindle_module target file)
  add_library(${target} MODULE ${ARGN})
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${file}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  target_include_directories(${target} PRIVATE include renderer)
  target_compile_definitions(${target} PRIVATE ${SPINDLE_CORE_DEFINITIONS})
  target_link_libraries(${target} PRIVATE spindle_flags glm::glm)
endfunction()
spindle_module(spindle_oiio spindle-oiio renderer/image/oiio_images.cpp renderer/image/oiio_display.cpp renderer/image/oiio_preview.cpp
               renderer/sequence/atomic_file.cpp)
target_link_libraries(spindle_oiio PRIVATE PkgConfig::OIIO)
spindle_module(spindle_exr_dwa spindle-exr-dwa renderer/image/exr_dwa.cpp renderer/image/frame_attributes.cpp)
target_link_libraries(spindle_exr_dwa PRIVATE OpenEXR::OpenEXR)

add_executable(spindle
  renderer/cli/main.cpp
  renderer/cli/transforms_command.cpp
  renderer/cli/render_command.cpp
  renderer/cli/progress.cpp
  renderer/cli/signals.cpp
  renderer/cli/diff_command.cpp
  renderer/cli/diff_json.cpp
  renderer/cli/diff_report.cpp
  renderer/cli/preview_command.cpp
  renderer/cli/export_mesh_command.cpp)
target_include_directories(spindle PRIVATE renderer)
target_link_libraries(spindle PRIVATE spindle_core spindle_flags CLI11::CLI11 TBB::tbb)
add_dependencies(spindle spindle_oiio spindle_exr_dwa)

install(TARGETS spindle RUNTIME DESTINATION bin)
install(TARGETS spindle_oiio spindle_exr_dwa LIBRARY DESTINATION lib/spindle)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
