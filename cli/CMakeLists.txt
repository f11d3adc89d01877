# The commands (their registry and the study runner) as a library: the crushlab executable and the
# Python package (python/) run the same commands. It links the bridge's case reader only; the
# bridge's run (and with it deal.II, PETSc, MPI) is in crushlab-bridge, which `crushlab bridge`
# starts (sibling.hpp), as `crushlab fem` starts crushlab-fem.
add_library(crushlab_cli STATIC commands.cpp study.cpp sibling.cpp cli_main.cpp)
target_include_directories(crushlab_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(crushlab_cli PUBLIC crushlab_dem crushlab_bridge_case)
add_executable(crushlab main.cpp)
target_link_libraries(crushlab PRIVATE crushlab_cli)
add_executable(crushlab-bridge bridge_main.cpp)
target_link_libraries(crushlab-bridge PRIVATE crushlab_cli crushlab_bridge)
add_dependencies(crushlab crushlab-bridge crushlab-fem)  # the commands that start them find them built
