# Unit tests of the shared scene/material component.
add_executable(test_wood test_material.cpp test_scene.cpp test_failure_criterion.cpp test_beam_theory.cpp
  test_staged_directory.cpp test_scene_regressions.cpp test_fibre_file.cpp test_crack_band.cpp)
target_link_libraries(test_wood PRIVATE pbdwood::wood GTest::gtest_main pbdwood_warnings
  pbdwood_optimise nlohmann_json::nlohmann_json)  # json only to build test scenes
# The example scene is read from the source tree; bad scenes are written inline in the tests.
target_compile_definitions(test_wood PRIVATE
  PBDWOOD_EXAMPLE_SCENE="${PROJECT_SOURCE_DIR}/scenes/spruce-cantilever.json"
  PBDWOOD_SCENE_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/scene_regressions")
gtest_discover_tests(test_wood PROPERTIES LABELS unit)
