# The commands (their registry and the study runner) as a library: the crushlab executable and the
# Python package (python/) run the same commands.
add_library(crushlab_cli STATIC commands.cpp study.cpp)
target_include_directories(crushlab_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(crushlab_cli PUBLIC crushlab_dem crushlab_bridge)
add_executable(crushlab main.cpp)
target_link_libraries(crushlab PRIVATE crushlab_cli)
