# bridge: DEM <-> FEM comparison reports (docs/bridge.md). Reads the results of the DEM protocols
# (crushlab crush through crush's reader, crushlab calibrate) and calls the FEM verifier through its
# typed interface (fem_check/fem_command.hpp), so it links crushlab_fem (deal.II, PETSc) and with it
# the crushlab executable. It links the crushing protocol to replay one test for the DEM stress
# profile along the loading axis.
find_package(Threads REQUIRED)
add_library(crushlab_bridge STATIC bridge_case.cpp bridge_run.cpp)
target_include_directories(crushlab_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(crushlab_bridge PUBLIC crushlab_crush crushlab_analysis crushlab_io Eigen3::Eigen Threads::Threads)
# The verifier's interface headers are deal.II-free: link it only, so that deal.II's compile flags
# (-O2 -g, its definitions) stay with fem_check and do not reach the bridge and the crushlab executable.
target_link_libraries(crushlab_bridge PRIVATE $<LINK_ONLY:crushlab_fem>)
