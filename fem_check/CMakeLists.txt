# fem_check: deal.II + PETSc FEM grain stress verifier (docs/fem_check.md).
# Only grain_problem.cpp and grain_stress.cpp (elastic_grain_problem.hpp) include deal.II headers; the
# analytic references and the command (TOML, JSON) are plain C++.
add_library(crushlab_fem STATIC
  analytic.cpp
  gmsh_mesh.cpp
  grain_problem.cpp
  grain_stress.cpp
  fem_command.cpp
  fem_runtime.cpp)
target_include_directories(crushlab_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The gmsh .geo files (mesh.generator = "gmsh") are read from the source tree.
set_source_files_properties(gmsh_mesh.cpp PROPERTIES COMPILE_DEFINITIONS "CRUSHLAB_MESHES_DIR=\"${PROJECT_SOURCE_DIR}/meshes\"")
deal_ii_setup_target(crushlab_fem)
# deal_ii_setup_target uses the keyword-less signature: keep it keyword-less here too.
target_link_libraries(crushlab_fem crushlab_io)

add_executable(crushlab-fem main_fem.cpp)
target_link_libraries(crushlab-fem crushlab_fem)

add_subdirectory(tests)
