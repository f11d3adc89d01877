# dem: the DEM engine library (core data, contact models, neighbour search, walls, engine, I/O,
# experiments). The `crushlab` CLI in ../cli links it.
add_library(crushlab_dem
  core/particles.cpp
  bonds/bond_store.cpp
  bonds/bond_modifiers.cpp
  clumps/clump_store.cpp
  contact/contact_model.cpp
  contact/pair_properties.cpp
  contact/viscous_damping.cpp
  neighbor/neighbor_list.cpp
  engine/energy_ledger.cpp
  engine/simulation.cpp
  engine/time_step_policy.cpp
  io/packing_file.cpp
  io/checked_table.cpp
  io/scene_case.cpp
  io/shared_keys.cpp
  io/hdf5_file.cpp
  io/json_writer.cpp
  io/vtk_writer.cpp
  bench/contact_bench.cpp
  experiments/scene_run.cpp
  experiments/servo_box.cpp
  experiments/macrograin_generation.cpp
  analysis/measurement_sphere.cpp
  analysis/fragments.cpp
  analysis/weibull.cpp
  io/svg_plot.cpp
  io/crush_plots.cpp
  io/grain_file.cpp
  io/generation_case.cpp
  io/crush_case.cpp
  io/results_folder.cpp
  io/crush_checkpoint.cpp
  analysis/crush_validity.cpp
  experiments/crushing_test.cpp
  experiments/crush_series.cpp
  experiments/size_effect_report.cpp
)
target_include_directories(crushlab_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The engine's hot loops gain from FMA/AVX on the build machine; switch off for portable binaries.
option(CRUSHLAB_NATIVE "Optimise the engine for the build machine's CPU (-march=native)" ON)
target_compile_options(crushlab_dem PRIVATE -O3 $<IF:$<BOOL:${CRUSHLAB_NATIVE}>,-march=native,-march=x86-64-v2>)
target_link_libraries(crushlab_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus PkgConfig::HDF5)
