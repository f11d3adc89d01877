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
crushlab_test(test_random)
crushlab_test(test_contact_kernels)
crushlab_test(test_simd_kernels)
crushlab_test(test_simulation_api)
crushlab_test(test_hertz_impact)
crushlab_test(test_restitution)
crushlab_test(test_sliding_sphere)
crushlab_test(test_contact_options)
crushlab_test(test_energy_conservation)
crushlab_test(test_ledger_options)
crushlab_test(test_settling)
# --- neighbour search ---
crushlab_test(test_neighbor_search)
crushlab_test(test_determinism)
# --- servo walls ---
crushlab_test(test_servo_walls)
# --- parallel bonds ---
crushlab_test(test_parallel_bond)
crushlab_test(test_bond_modifiers)
# --- clumps ---
crushlab_test(test_clumps)
# --- fragments ---
crushlab_test(test_fragments)
# --- Weibull statistics, SVG plots ---
crushlab_test(test_weibull)
crushlab_test(test_svg_plot)
# --- macrograin generation ---
crushlab_test(test_macrograin_generation)
# --- case files ---
crushlab_test(test_case_files)
target_compile_definitions(test_case_files PRIVATE CRUSHLAB_BINARY="$<TARGET_FILE:crushlab>")
target_link_libraries(test_case_files PRIVATE crushlab_bridge_case)
add_dependencies(test_case_files crushlab)
# --- single-grain crushing tests ---
crushlab_test(test_crushing)
# --- architecture: no #include points up a layer (cmake/check_layers.cmake) ---
add_test(NAME architecture.layers
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
# --- robustness through the command line: output paths, full disk, kills, leftovers; refused inputs ---
foreach(t test_robustness test_robustness_inputs)
  crushlab_test(${t})
  target_compile_definitions(${t} PRIVATE CRUSHLAB_BINARY="$<TARGET_FILE:crushlab>")
  add_dependencies(${t} crushlab crushlab-fem)
endforeach()
# --- oedometer (report §4): tiny specimen end to end, resume ---
crushlab_test(test_oedometer)
crushlab_test(test_oedometer_analysis)
# --- calibration (issue 15): Love–Weber stress, virtual material tests ---
crushlab_test(test_calibration)
target_compile_definitions(test_calibration PRIVATE CRUSHLAB_BINARY="$<TARGET_FILE:crushlab>")
add_dependencies(test_calibration crushlab)
# --- bridge (issue 15): DEM contact sets on the FEM sphere ---
crushlab_test(test_bridge)
target_link_libraries(test_bridge PRIVATE crushlab_bridge)
target_compile_definitions(test_bridge PRIVATE CRUSHLAB_BINARY="$<TARGET_FILE:crushlab>")
add_dependencies(test_bridge crushlab crushlab-fem)
target_compile_definitions(test_oedometer PRIVATE CRUSHLAB_BINARY="$<TARGET_FILE:crushlab>")
add_dependencies(test_oedometer crushlab)
# --- studies (issue 27): --set through the readers; crushlab study / check on tiny studies ---
crushlab_test(test_studies)
target_compile_definitions(test_studies PRIVATE CRUSHLAB_BINARY="$<TARGET_FILE:crushlab>")
add_dependencies(test_studies crushlab)
# --- a crushing series over MPI ranks (issue 12): same tests.csv as one process; kill + resume ---
add_test(NAME series.MpiRanksGiveTheSameSeries
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_series.sh $<TARGET_FILE:crushlab>
                 ${CMAKE_CURRENT_SOURCE_DIR}/cases_crush/short_2mm.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_series_work)
set_tests_properties(series.MpiRanksGiveTheSameSeries PROPERTIES TIMEOUT 900)
# --- a study over MPI ranks (issue 27): the variants spread over the ranks, the same table ---
add_test(NAME study.MpiRanksShareTheVariants
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_study.sh $<TARGET_FILE:crushlab>
                 ${CMAKE_CURRENT_SOURCE_DIR}/cases_crush/short_2mm.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_study_work)
set_tests_properties(study.MpiRanksShareTheVariants PROPERTIES TIMEOUT 900)
