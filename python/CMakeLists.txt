# The Python module `targetkit` (docs/python.md): the compiled part targetkit/_core (pybind11)
# is built into build/python/targetkit/ next to a copy of python/targetkit/*.py, so that
# PYTHONPATH=build/python imports it; scripts/setup.sh installs that directory for Debian's
# /usr/bin/python3. Debian's interpreter is the default: its numpy, matplotlib and pytest are
# the packages scripts/setup.sh installs (another python3 on PATH may lack them).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(TK_PY_DIR ${CMAKE_BINARY_DIR}/python/targetkit)
# NO_EXTRAS: no link-time optimization or stripping (the libraries are not LTO objects).
pybind11_add_module(targetkit_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(targetkit_python PROPERTIES OUTPUT_NAME _core
                                                  LIBRARY_OUTPUT_DIRECTORY ${TK_PY_DIR})
target_link_libraries(targetkit_python PRIVATE targetkit::targetkit nlohmann_json::nlohmann_json)
target_compile_options(targetkit_python PRIVATE -Wall -Wextra)
file(GLOB TK_PY_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/targetkit/*.py)
foreach(f IN LISTS TK_PY_SRC)
  get_filename_component(n ${f} NAME)
  add_custom_command(TARGET targetkit_python POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${TK_PY_DIR}/${n})
endforeach()

if(TARGETKIT_BUILD_TESTS)
  # The pytest suite (tests/python) against the built module and the built command.
  add_test(NAME python_pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_SOURCE_DIR}/tests/python
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(python_pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TARGETKIT_CLI=$<TARGET_FILE:targetkit>"
    TIMEOUT 600)
endif()
