# bridge: DEM <-> FEM comparison reports (docs/bridge.md), in two libraries:
# - crushlab_bridge_case: the bridge case's keys, reader and check (no FEM). The crushlab executable
#   links this one only, so that its commands do not load deal.II, PETSc and MPI (~200 shared
#   libraries, ~0.7 s of start-up for every command).
# - crushlab_bridge: the run. It reads the DEM results (a crushing series through crush's reader,
#   crushlab calibrate's summaries) and calls the FEM verifier in-process through its typed interface
#   (fem_check/fem_command.hpp), so it links crushlab_fem; it links the crushing protocol to replay
#   one test for the DEM stress profile along the loading axis. The executable crushlab-bridge
#   (cli/bridge_main.cpp) links it; `crushlab bridge` starts that executable.
find_package(Threads REQUIRED)
add_library(crushlab_bridge_case STATIC bridge_case.cpp)
target_include_directories(crushlab_bridge_case PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(crushlab_bridge_case PUBLIC crushlab_io crushlab_setup)
add_library(crushlab_bridge STATIC bridge_run.cpp)
target_include_directories(crushlab_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(crushlab_bridge PUBLIC crushlab_bridge_case crushlab_crush crushlab_analysis crushlab_io Eigen3::Eigen Threads::Threads)
# The verifier's interface headers are deal.II-free: link it only, so that deal.II's compile flags
# (-O2 -g, its definitions) stay with fem_check and do not reach the bridge.
target_link_libraries(crushlab_bridge PRIVATE $<LINK_ONLY:crushlab_fem>)
