# dem: the DEM engine, one library per layer (README "Architecture"). A layer links only the
# layers below it, and cmake/check_layers.cmake (run before any of them is compiled, and as the
# ctest `architecture.layers`) rejects an #include that points up a layer or across protocols.
#
#   core                                  particles (SoA), materials, Vec3, quaternion
#   io                 -> core            generic leaf: checked TOML + key docs, case errors, JSON,
#                                         HDF5, SVG, VTK, results folders, checkpoint container,
#                                         packing and grain files
#   models             -> core            contact/ bonds/ clumps/ walls/ neighbor/: physical laws
#                                         for one pair or one bond, their stores, neighbour search
#   analysis           -> models          fragments, measurement sphere, Weibull statistics
#   engine             -> models          the time loop, energy ledger, time-step policy, servo box
#   setup              -> engine, io      readers of the case keys that several protocols share
#   protocols          -> setup, analysis scene/ generation/ crush/ oedometer/ calibration/ bench/ (one folder each; a
#                                         protocol does not include another)
#   cli (../cli)       -> protocols
# The engine's hot loops gain from FMA/AVX on the build machine; switch off for portable binaries.
option(CRUSHLAB_NATIVE "Optimise the engine for the build machine's CPU (-march=native)" ON)
# -ffp-contract=off: no multiply-add is fused behind the source's back (GCC's default for C++ is
# "fast"), so that the SIMD kernels and the scalar reference perform the same IEEE operations and
# every SIMD target and -march gives the same numbers (docs/performance.md, "Rounding").
set(CRUSHLAB_LAYER_FLAGS -O3 -ffp-contract=off $<IF:$<BOOL:${CRUSHLAB_NATIVE}>,-march=native,-march=x86-64-v2>)
# The pair and bond kernels over eight pairs / bonds at a time (engine/pair_kernels_simd.cpp, Google
# Highway, run-time dispatch); OFF runs the scalar reference kernels.
option(CRUSHLAB_SIMD "Vectorised pair and bond kernels (Google Highway, run-time dispatch)" ON)
find_package(hwy REQUIRED)

# Provenance (io/build_info.hpp): the git state at every build, compiler and flags (with
# -march=native resolved to the CPU it means) at configure time.
if(CRUSHLAB_NATIVE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -march=native -Q --help=target
                  OUTPUT_VARIABLE _target_help ERROR_QUIET)
  string(REGEX MATCH "-march=[ \t]+([A-Za-z0-9_.-]+)" _m "${_target_help}")
  set(CRUSHLAB_MARCH "native (${CMAKE_MATCH_1})")
else()
  set(CRUSHLAB_MARCH "x86-64-v2")
endif()
set(CRUSHLAB_ENGINE_FLAGS_TEXT "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE} -O3 -ffp-contract=off -march=${CRUSHLAB_MARCH}")
string(STRIP "${CRUSHLAB_ENGINE_FLAGS_TEXT}" CRUSHLAB_ENGINE_FLAGS_TEXT)
set(CRUSHLAB_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(crushlab_build_commit
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${CRUSHLAB_GENERATED_DIR}/build_commit.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${CRUSHLAB_GENERATED_DIR}/build_commit.hpp
  COMMENT "Recording the git state of the build")

function(crushlab_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;LINKS" ${ARGN})
  add_library(${name} STATIC ${L_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${CRUSHLAB_LAYER_FLAGS})
  target_link_libraries(${name} PUBLIC ${L_LINKS})
  add_dependencies(${name} crushlab_check_layers)
endfunction()

add_custom_target(crushlab_check_layers
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking that no #include points up a layer")

crushlab_layer(crushlab_core
  SOURCES core/particles.cpp
  LINKS Eigen3::Eigen)

crushlab_layer(crushlab_io
  SOURCES io/checked_table.cpp io/key_docs.cpp io/key_table.cpp io/hdf5_file.cpp io/json_writer.cpp io/svg_plot.cpp
          io/vtk_writer.cpp io/results_folder.cpp io/checkpoint_file.cpp io/record_reader.cpp io/packing_file.cpp io/mpi_ranks.cpp
          io/grain_file.cpp io/json_reader.cpp io/build_info.cpp io/run_control.cpp
  LINKS crushlab_core tomlplusplus::tomlplusplus PkgConfig::HDF5 MPI::MPI_C)
add_dependencies(crushlab_io crushlab_build_commit)
target_include_directories(crushlab_io PRIVATE ${CRUSHLAB_GENERATED_DIR})
set_source_files_properties(io/build_info.cpp PROPERTIES COMPILE_DEFINITIONS
  "CRUSHLAB_VERSION=\"${PROJECT_VERSION}\";CRUSHLAB_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";CRUSHLAB_ENGINE_FLAGS=\"${CRUSHLAB_ENGINE_FLAGS_TEXT}\";CRUSHLAB_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")

crushlab_layer(crushlab_models
  SOURCES contact/contact_model.cpp contact/pair_properties.cpp contact/viscous_damping.cpp
          bonds/bond_store.cpp bonds/bond_modifiers.cpp clumps/clump_store.cpp
          neighbor/neighbor_list.cpp
  LINKS crushlab_core OpenMP::OpenMP_CXX)  # the neighbour list's displacement check is an OpenMP max-reduction

crushlab_layer(crushlab_analysis
  SOURCES analysis/fragments.cpp analysis/measurement_sphere.cpp analysis/weibull.cpp analysis/fits.cpp
          analysis/clusters.cpp analysis/stress_average.cpp
  LINKS crushlab_models)

crushlab_layer(crushlab_engine
  SOURCES engine/simulation.cpp engine/simulation_forces.cpp engine/simulation_stability.cpp
          engine/simulation_queries.cpp engine/simulation_checkpoint.cpp engine/energy_ledger.cpp engine/time_step_policy.cpp engine/servo_box.cpp
          engine/pair_kernels.cpp engine/pair_kernels_simd.cpp
  LINKS crushlab_models OpenMP::OpenMP_CXX hwy::hwy)
target_compile_definitions(crushlab_engine PRIVATE CRUSHLAB_SIMD=$<BOOL:${CRUSHLAB_SIMD}>)
# The SIMD kernels are compiled for every x86 target from SSE4 up (Highway's foreach_target), from a
# baseline below the build machine's, so that one binary dispatches to what the CPU it runs on has.
set_source_files_properties(engine/pair_kernels_simd.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v2")

crushlab_layer(crushlab_setup
  SOURCES setup/shared_keys.cpp setup/bond_variation.cpp setup/love_weber.cpp
  LINKS crushlab_engine crushlab_analysis crushlab_io)

crushlab_layer(crushlab_scene
  SOURCES scene/scene_case.cpp scene/scene_run.cpp
  LINKS crushlab_setup)

crushlab_layer(crushlab_generation
  SOURCES generation/generation_case.cpp generation/macrograin_generation.cpp generation/generation_study.cpp
          generation/generation_run.cpp
  LINKS crushlab_setup crushlab_analysis)

crushlab_layer(crushlab_crush
  SOURCES crush/crush_case.cpp crush/single_grain_crush.cpp crush/crush_validity.cpp
          crush/crush_series.cpp crush/crush_results.cpp crush/crush_checkpoint.cpp crush/crush_plots.cpp
          crush/size_effect_report.cpp
  LINKS crushlab_setup crushlab_analysis)

crushlab_layer(crushlab_oedometer
  SOURCES oedometer/oedometer_case.cpp oedometer/oedometer_records.cpp oedometer/oedometer_measures.cpp
          oedometer/oedometer_run.cpp oedometer/oedometer_analysis.cpp oedometer/oedometer_plots.cpp
          oedometer/oedometer_report.cpp
  LINKS crushlab_setup crushlab_analysis)

crushlab_layer(crushlab_calibration
  SOURCES calibration/calibration_case.cpp calibration/calibration_run.cpp
  LINKS crushlab_setup crushlab_analysis)

crushlab_layer(crushlab_bench
  SOURCES bench/contact_bench.cpp
  LINKS crushlab_setup)

# Everything of the DEM side, for the CLI and the tests.
add_library(crushlab_dem INTERFACE)
target_link_libraries(crushlab_dem INTERFACE crushlab_scene crushlab_generation crushlab_crush crushlab_oedometer crushlab_calibration crushlab_bench)
