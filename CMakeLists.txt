# crushlab — top-level build.
# Layout: dem/ (engine library), cli/ (the `crushlab` executable), tests/ (GoogleTest via ctest),
# fem_check/ (deal.II grain stress verifier), bridge/ (DEM <-> FEM comparison reports).
cmake_minimum_required(VERSION 3.25)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # deal.II's Debian package is "DebugRelease" and would otherwise make user code Debug.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

project(crushlab VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# --- The user's packages (all from Debian 12) -------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
# deal.II links the Open MPI build of HDF5; the engine uses the same one so that one executable
# never loads two HDF5 libraries.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_package(GTest REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# Open MPI (deal.II's and HDF5's): the crushing series spreads its tests over MPI ranks
find_package(MPI REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
message(STATUS "deal.II ${DEAL_II_PACKAGE_VERSION}, PETSc ${PETSC_VERSION}, HDF5 ${HDF5_VERSION}, gmsh ${GMSH_LIBRARY}")

add_compile_options(-Wall -Wextra)
enable_testing()
include(GoogleTest)

add_subdirectory(dem)
add_subdirectory(cli)
add_subdirectory(fem_check)
add_subdirectory(bridge)

add_subdirectory(tests)
