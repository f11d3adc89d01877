# bridge: DEM <-> FEM comparison reports (docs/bridge.md). Reads the results of the DEM protocols
# (crushlab crush, crushlab calibrate) through the io layer and runs crushlab-fem as a program,
# so it does not link deal.II. It links the crushing protocol to replay one test for the DEM stress
# profile along the loading axis.
find_package(Threads REQUIRED)
add_library(crushlab_bridge STATIC bridge_case.cpp bridge_run.cpp)
target_include_directories(crushlab_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(crushlab_bridge PUBLIC crushlab_crush crushlab_analysis crushlab_io Eigen3::Eigen Threads::Threads)
