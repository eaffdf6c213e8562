cmake_minimum_required(VERSION 3.25)
project(targetkit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The Python module (python/) links the static module libraries into a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TARGETKIT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TARGETKIT_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(TARGETKIT_BUILD_PYTHON "Build the Python module targetkit (pybind11)" ON)
option(TARGETKIT_WITH_MPI "Split Monte Carlo campaigns and sweeps over MPI ranks (OpenMPI)" ON)
option(TARGETKIT_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer"
       OFF)
if(TARGETKIT_SANITIZE)
  # scripts/sanitize.sh: a Debug build at -O1 with both sanitizers, any report fatal.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TargetkitDependencies)

# One static library per module (src/<module>/*.cpp), linked to the modules its code includes
# (DESIGN.md's order; a module never links one after it) and privately to the third-party
# libraries only it uses: ERFA in core and ephemeris, yaml-cpp, nlohmann-json and OpenSSL
# (result.json's scenario hash) in io. The Ipopt reference optimizers (src/<module>/reference/)
# and the Ipopt trajectory optimizer (src/<module>/optimization/, a design tool the CLI runs)
# form their own targets so that flight code never links an NLP solver. targetkit::targetkit is
# all of them (also for other CMake projects: find_package(targetkit), below).
set(TK_MODULES core ephemeris dynamics propagation targeting optimal descent sim io)
set(TK_DEPS_core "")
set(TK_DEPS_ephemeris tk_core)
set(TK_DEPS_dynamics tk_core tk_ephemeris)
set(TK_DEPS_propagation tk_core tk_ephemeris tk_dynamics)
set(TK_DEPS_targeting tk_core tk_ephemeris tk_dynamics tk_propagation)
set(TK_DEPS_optimal tk_core tk_dynamics tk_propagation)
set(TK_DEPS_descent tk_core)
set(TK_DEPS_sim tk_core tk_descent)
set(TK_DEPS_io tk_core tk_ephemeris tk_dynamics tk_propagation tk_targeting tk_optimal tk_descent
               tk_sim)
set(TK_PRIVATE_core tk::erfa)
set(TK_PRIVATE_ephemeris tk::erfa)
set(TK_PRIVATE_io yaml-cpp OpenSSL::Crypto)
set(TK_PUBLIC_io nlohmann_json::nlohmann_json)  # in io's public headers (result.json)
set(TK_EXPORTED "")
add_library(targetkit_lib INTERFACE)
add_library(targetkit::targetkit ALIAS targetkit_lib)
set_target_properties(targetkit_lib PROPERTIES EXPORT_NAME targetkit)
foreach(mod IN LISTS TK_MODULES)
  file(GLOB_RECURSE mod_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${mod}/*.cpp)
  list(FILTER mod_src EXCLUDE REGEX "/(reference|mpi|optimization)/")
  if(mod_src)
    add_library(tk_${mod} STATIC ${mod_src})
    target_include_directories(tk_${mod} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:include>)
    target_compile_definitions(tk_${mod} PUBLIC TARGETKIT_VERSION="${PROJECT_VERSION}")
    target_link_libraries(tk_${mod} PUBLIC Eigen3::Eigen fmt::fmt ${TK_DEPS_${mod}}
                                           ${TK_PUBLIC_${mod}} PRIVATE ${TK_PRIVATE_${mod}})
    target_compile_options(tk_${mod} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    target_link_libraries(targetkit_lib INTERFACE tk_${mod})
    list(APPEND TK_EXPORTED tk_${mod})
  endif()
  file(GLOB_RECURSE ref_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${mod}/reference/*.cpp)
  if(ref_src)
    add_library(tk_${mod}_reference STATIC ${ref_src})
    target_link_libraries(tk_${mod}_reference PUBLIC tk_${mod} PkgConfig::IPOPT)
    target_compile_options(tk_${mod}_reference PRIVATE -Wall -Wextra)
    list(APPEND TK_EXPORTED tk_${mod}_reference)
  endif()
  file(GLOB_RECURSE opt_src CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/src/${mod}/optimization/*.cpp)
  if(opt_src)
    add_library(tk_${mod}_optimization STATIC ${opt_src})
    target_link_libraries(tk_${mod}_optimization PUBLIC tk_${mod} PkgConfig::IPOPT)
    target_compile_options(tk_${mod}_optimization PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    target_link_libraries(targetkit_lib INTERFACE tk_${mod}_optimization)
    list(APPEND TK_EXPORTED tk_${mod}_optimization)
  endif()
endforeach()
# The scenario runs chain the targeter and its optimizer.
target_link_libraries(tk_io PUBLIC tk_targeting_optimization)
target_include_directories(targetkit_lib INTERFACE
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:include>)

# MPI ranks as a sim::ProcessGroup (src/sim/mpi/): only the CLI links it, so the library and its
# tests build without MPI.
if(TARGETKIT_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API from C++, without the MPI-2 C++ bindings
  find_package(MPI COMPONENTS CXX)
endif()
if(TARGETKIT_WITH_MPI AND MPI_CXX_FOUND)
  add_library(tk_sim_mpi STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/mpi/mpi_process_group.cpp)
  target_link_libraries(tk_sim_mpi PUBLIC tk_sim PRIVATE MPI::MPI_CXX)
  # The C API only: no MPI C++ bindings (removed from the MPI standard).
  target_compile_definitions(tk_sim_mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  target_compile_options(tk_sim_mpi PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  set(TARGETKIT_HAVE_MPI ON)
else()
  set(TARGETKIT_HAVE_MPI OFF)
  message(STATUS "targetkit: built without MPI (campaigns run in one process)")
endif()

add_executable(targetkit apps/targetkit/main.cpp)
if(TARGETKIT_HAVE_MPI)
  # OpenMPI first among the executable's libraries: Debian's sequential MUMPS (linked by Ipopt)
  # exports stub MPI_Init / MPI_Comm_rank / MPI_Finalize, and a library listed before libmpi
  # would shadow OpenMPI's symbols (every rank would be rank 0). CliTest Campaigns.* catch it.
  target_link_libraries(targetkit PRIVATE MPI::MPI_CXX tk_sim_mpi)
  target_compile_definitions(targetkit PRIVATE TARGETKIT_HAVE_MPI=1)
endif()
target_link_libraries(targetkit PRIVATE targetkit::targetkit CLI11::CLI11 fmt::fmt)
target_compile_options(targetkit PRIVATE -Wall -Wextra -Wpedantic)

# `cmake --install build [--prefix P]`: the program in P/bin and its plot scripts in
# P/share/targetkit/scripts, where `targetkit plot` looks for them (next to the executable).
include(GNUInstallDirs)
install(TARGETS targetkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scripts/ DESTINATION ${CMAKE_INSTALL_DATADIR}/targetkit/scripts
        FILES_MATCHING PATTERN "*.py")
# The library for other CMake projects: headers in P/include, the module libraries in P/lib and
# P/lib/cmake/targetkit/targetkitConfig.cmake, so that find_package(targetkit) gives
# targetkit::targetkit (and targetkit::tk_<module>); the config finds the same Debian packages
# (cmake/TargetkitDependencies.cmake). tests/package builds such a project (Package.*).
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS targetkit_lib ${TK_EXPORTED} EXPORT targetkitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT targetkitTargets NAMESPACE targetkit::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/targetkit)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/targetkitConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/targetkitConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/targetkit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/targetkitConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/targetkitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/targetkitConfigVersion.cmake
              cmake/TargetkitDependencies.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/targetkit)

if(TARGETKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TARGETKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TARGETKIT_BUILD_PYTHON)
  add_subdirectory(python)
endif()
