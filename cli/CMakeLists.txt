add_executable(crushlab main.cpp commands.cpp study.cpp)
target_link_libraries(crushlab PRIVATE crushlab_dem crushlab_bridge)
