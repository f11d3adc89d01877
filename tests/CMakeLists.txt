# GoogleTest suites, run through ctest. Each test compares against a closed-form solution or an
# independent computation with a stated tolerance.
include(GoogleTest)

function(crushlab_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE crushlab_dem GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CRUSHLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# --- engine physics (contact kernels, impacts, restitution, friction, energy, settling) ---
# --- neighbour search ---
# --- case files ---
