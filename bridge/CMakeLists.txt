# bridge: DEM <-> FEM comparison reports (docs/bridge.md). Reads the results of the DEM protocols
# (crushlab crush, crushlab calibrate) through the io layer and runs crushlab-fem as a program,
# so it links neither a protocol nor deal.II.
find_package(Threads REQUIRED)
add_library(crushlab_bridge STATIC bridge_case.cpp bridge_run.cpp)
target_include_directories(crushlab_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(crushlab_bridge PUBLIC crushlab_analysis crushlab_io Eigen3::Eigen Threads::Threads)
