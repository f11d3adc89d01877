# crushlab — top-level build.
# Layout: dem/ (engine library), cli/ (the `crushlab` executable), tests/ (GoogleTest via ctest),
# fem_check/ (deal.II grain stress verifier), bridge/ (DEM <-> FEM comparison reports),
# python/ (the Python package `crushlab`, when pybind11 is found).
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

# The Python package (python/, docs/python.md) when pybind11 is found (Debian: pybind11-dev);
# without it everything else builds as before. Its module links the libraries of dem/, bridge/
# and cli/, so they are compiled position-independent (below, after they are defined;
# -fno-semantic-interposition keeps the engine's in-file calls inlinable, as in the executable;
# the numbers are the same: -ffp-contract=off, no fast-math).
option(CRUSHLAB_PYTHON "Build the Python package (needs pybind11)" ON)
if(CRUSHLAB_PYTHON)
  # Debian's interpreter (with python3-numpy, -h5py, -matplotlib, -pytest), not a pyenv shim on PATH
  if(EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python of the crushlab package")
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(pybind11_FOUND AND Python_FOUND)
    message(STATUS "Python package: pybind11 ${pybind11_VERSION}, Python ${Python_VERSION} ${Python_EXECUTABLE} (build/python/crushlab)")
  else()
    message(STATUS "Python package: skipped (pybind11 or the Python headers not found: apt-get install pybind11-dev python3-dev)")
    set(CRUSHLAB_PYTHON OFF)
  endif()
endif()

add_compile_options(-Wall -Wextra)
enable_testing()
include(GoogleTest)

add_subdirectory(dem)
add_subdirectory(cli)
add_subdirectory(fem_check)
add_subdirectory(bridge)
if(CRUSHLAB_PYTHON)
  foreach(dir dem bridge cli)  # the libraries the module links
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t ${targets})
      get_target_property(type ${t} TYPE)
      if(type STREQUAL "STATIC_LIBRARY")
        set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)
        target_compile_options(${t} PRIVATE -fno-semantic-interposition)
      endif()
    endforeach()
  endforeach()
  add_subdirectory(python)
endif()

add_subdirectory(tests)
