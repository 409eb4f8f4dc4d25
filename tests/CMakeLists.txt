find_package(GTest REQUIRED)
find_package(ZLIB REQUIRED)  # the reference inflater, for run_deflate_test
include(GoogleTest)

add_executable(spindle_tests
  rotation_test.cpp
  interpolation_test.cpp
  frame_spec_test.cpp
  scene_loader_test.cpp
  passes_test.cpp
  image_statistics_test.cpp
  animation_test.cpp
  motion_test.cpp
  geometry_test.cpp
  obj_export_test.cpp
  cpu_features_test.cpp
  atomic_file_test.cpp
  exit_code_test.cpp
  pixel_plane_test.cpp
  row_progress_test.cpp
  half_float_test.cpp
  run_deflate_test.cpp
  srgb8_test.cpp
  image_io_test.cpp
  streaming_test.cpp
  renderer_test.cpp
  renderer_motion_blur_test.cpp
  path_integrator_test.cpp
  film_test.cpp
  light_agreement_test.cpp
  bsdf_test.cpp
  materials_render_test.cpp
  textures_test.cpp
  animated_textures_test.cpp
  cryptomatte_test.cpp
  color_management_test.cpp
  output_path_test.cpp
  frame_metadata_test.cpp
  path_map_test.cpp
  sequence_test.cpp
  frame_check_test.cpp
)
target_include_directories(spindle_tests PRIVATE ${PROJECT_SOURCE_DIR}/renderer)
target_link_libraries(spindle_tests PRIVATE spindle_core spindle_flags GTest::gtest_main ZLIB::ZLIB)
target_compile_definitions(spindle_tests PRIVATE SPINDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The tests read images back through the image module (OpenImageIO) and write DWA
# through its module: both are built beside spindle.
gtest_discover_tests(spindle_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "SPINDLE_MODULE_DIR=${CMAKE_BINARY_DIR}")
add_dependencies(spindle_tests spindle_oiio spindle_exr_dwa)

# The wide kernel builds share no symbol with the baseline code (see the script).
add_test(NAME kernel_symbols COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kernel_symbols.sh ${SPINDLE_KERNEL_OBJECTS} COMMAND_EXPAND_LISTS)
set_tests_properties(kernel_symbols PROPERTIES SKIP_RETURN_CODE 77)

# Command-line tests: bash scripts that drive the built binary.
foreach(cli_test transforms render farm diff startup film report preview path docs textures suite)
  add_test(NAME cli_${cli_test}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${cli_test}_test.sh $<TARGET_FILE:spindle> ${PROJECT_SOURCE_DIR})
endforeach()
set_tests_properties(cli_farm PROPERTIES TIMEOUT 300)
set_tests_properties(cli_diff cli_film cli_report cli_preview cli_suite PROPERTIES SKIP_RETURN_CODE 77)

# A real one-node Slurm cluster (root only; skipped where Slurm can't be installed).
add_test(NAME farm_slurm
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/slurm_test.sh $<TARGET_FILE:spindle> ${PROJECT_SOURCE_DIR})
set_tests_properties(farm_slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)

# Golden images of every scene: tests/golden/suite.yaml through `spindle suite`
# (SPINDLE_UPDATE_GOLDEN=1 ctest -R golden rewrites them). cli_suite tests the command.
add_test(NAME golden_images
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden_test.sh $<TARGET_FILE:spindle> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR})

# Benchmarks (not tests): tests/bench/bench.sh runs them.
add_executable(spindle_embree_floor bench/embree_floor.cpp)
target_include_directories(spindle_embree_floor PRIVATE ${PROJECT_SOURCE_DIR}/renderer)
target_link_libraries(spindle_embree_floor PRIVATE spindle_core spindle_flags)
add_executable(spindle_thread_scaling bench/thread_scaling.cpp)
target_link_libraries(spindle_thread_scaling PRIVATE spindle_core spindle_flags)
add_executable(spindle_encode bench/encode.cpp)
target_link_libraries(spindle_encode PRIVATE spindle_core spindle_flags)

# The scene loader, animation and mesher under libFuzzer (the clang-sanitize preset): a
# minute over the committed seed corpus, new inputs kept in the build folder.
if(SPINDLE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SPINDLE_FUZZ needs clang (libFuzzer): use the clang-sanitize preset")
  endif()
  add_executable(spindle_scene_fuzz fuzz/scene_fuzz.cpp)
  target_link_libraries(spindle_scene_fuzz PRIVATE spindle_core spindle_flags)
  target_link_options(spindle_scene_fuzz PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz_scene
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh $<TARGET_FILE:spindle_scene_fuzz>
                   ${CMAKE_CURRENT_SOURCE_DIR}/fuzz ${CMAKE_BINARY_DIR}/fuzz 60)
  set_tests_properties(fuzz_scene PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
endif()
