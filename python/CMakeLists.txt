# python/: the Python package `crushlab` (docs/python.md), built when pybind11 is found (top-level
# CMakeLists.txt). build/python/crushlab/ holds the package: the pure-Python modules of
# python/crushlab/ (copied at every build) and the C++ module _crushlab, which runs the CLI's
# commands in-process. Use: PYTHONPATH=build/python /usr/bin/python3 -c "import crushlab".
set(CRUSHLAB_PY_DIR ${CMAKE_BINARY_DIR}/python/crushlab)
pybind11_add_module(_crushlab MODULE module.cpp simulation.cpp)
target_link_libraries(_crushlab PRIVATE crushlab_cli)
target_compile_definitions(_crushlab PRIVATE CRUSHLAB_CLI_EXECUTABLE="$<TARGET_FILE:crushlab>")
set_target_properties(_crushlab PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CRUSHLAB_PY_DIR})
add_dependencies(_crushlab crushlab crushlab_check_layers)  # the study's variants run the executable

file(GLOB CRUSHLAB_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crushlab/*.py)
set(copied "")
foreach(src ${CRUSHLAB_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${CRUSHLAB_PY_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${CRUSHLAB_PY_DIR}/${name}
                     DEPENDS ${src})
  list(APPEND copied ${CRUSHLAB_PY_DIR}/${name})
endforeach()
add_custom_target(crushlab_python ALL DEPENDS ${copied} _crushlab)

# pytest under ctest: the API, an in-process crushing run and the results readers, the example
add_test(NAME python.pytest
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(python.pytest PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;CRUSHLAB_BINARY=$<TARGET_FILE:crushlab>;CRUSHLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg"
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
