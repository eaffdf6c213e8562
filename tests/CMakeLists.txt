find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per module: tests/<module>/*.cpp -> test_<module>, linked to that
# module's library (and so to the modules it uses). tests/cli drives the built command;
# tests/support holds what the tests share (its own tests: test_support).
file(GLOB TK_TEST_MODULES LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(mod IN LISTS TK_TEST_MODULES)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${mod} AND NOT mod STREQUAL "data"
     AND NOT mod STREQUAL "fuzz")
    file(GLOB TK_TEST_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${mod}/*.cpp)
    if(TK_TEST_SRC)
      add_executable(test_${mod} ${TK_TEST_SRC})
      # tests/support: what the tests share (the derivative checker, derivative_check.hpp)
      target_include_directories(test_${mod} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
      if(TARGET tk_${mod})
        target_link_libraries(test_${mod} PRIVATE tk_${mod})
      else()
        target_link_libraries(test_${mod} PRIVATE targetkit::targetkit)
      endif()
      if(TARGET tk_${mod}_reference)
        target_link_libraries(test_${mod} PRIVATE tk_${mod}_reference)
      endif()
      if(TARGET tk_${mod}_optimization)
        target_link_libraries(test_${mod} PRIVATE tk_${mod}_optimization)
      endif()
      target_link_libraries(test_${mod} PRIVATE GTest::gtest GTest::gtest_main yaml-cpp
                                                nlohmann_json::nlohmann_json)
      target_compile_definitions(test_${mod} PRIVATE
        TK_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
        TK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
      if(mod STREQUAL "cli")
        target_compile_definitions(test_${mod} PRIVATE TK_CLI_PATH="$<TARGET_FILE:targetkit>"
                                   TK_BUILD_DIR="${CMAKE_BINARY_DIR}"
                                   TK_CMAKE_COMMAND="${CMAKE_COMMAND}")
        add_dependencies(test_${mod} targetkit)
        if(TARGETKIT_HAVE_MPI)
          target_compile_definitions(test_${mod} PRIVATE TK_MPIEXEC="${MPIEXEC_EXECUTABLE}")
          # One rank aborting while another waits in a collective (test_campaigns).
          add_executable(mpi_abort_probe ${CMAKE_CURRENT_SOURCE_DIR}/cli/probes/mpi_abort_probe.cpp)
          target_link_libraries(mpi_abort_probe PRIVATE tk_sim_mpi)
          target_compile_definitions(test_${mod} PRIVATE
                                     TK_MPI_ABORT_PROBE="$<TARGET_FILE:mpi_abort_probe>")
          add_dependencies(test_${mod} mpi_abort_probe)
        endif()
      endif()
      gtest_discover_tests(test_${mod} DISCOVERY_TIMEOUT 120
                           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    endif()
  endif()
endforeach()

add_subdirectory(fuzz)  # the scenario-loader fuzzer and its smoke run (not a GoogleTest module)

# The plot scripts' data preparation (tests/plots, pytest on hand-made results; no build needed).
if(DEFINED Python_EXECUTABLE)
  set(TK_PLOTS_PYTHON ${Python_EXECUTABLE})
elseif(EXISTS /usr/bin/python3)
  set(TK_PLOTS_PYTHON /usr/bin/python3)
else()
  find_program(TK_PLOTS_PYTHON python3)
endif()
if(TK_PLOTS_PYTHON)
  add_test(NAME plots_pytest
           COMMAND ${TK_PLOTS_PYTHON} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/plots
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(plots_pytest PROPERTIES ENVIRONMENT "MPLBACKEND=Agg" TIMEOUT 300)
endif()

# The installed library used by another CMake project (find_package(targetkit)): install into a
# scratch prefix, configure, build and run tests/package/consumer against it. Not in the
# sanitized build (scripts/sanitize.sh): its static libraries need the sanitizer runtimes, which
# a consumer project does not link; the release suite runs it.
if(NOT TARGETKIT_SANITIZE)
  add_test(NAME Package.FindPackageConsumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package/consumer
                   -DWORK_DIR=${CMAKE_BINARY_DIR}/package-test
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
  set_tests_properties(Package.FindPackageConsumer PROPERTIES TIMEOUT 600)
endif()
