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

# One static library per module (src/<module>/*.cpp); a module links the modules above it in
# the DESIGN.md order. The Ipopt reference optimizers (src/<module>/reference/) and the Ipopt
# trajectory optimizer (src/<module>/optimization/, a design tool the CLI runs) form their own
# targets so that flight code never links an NLP solver. targetkit::targetkit is all of them.
set(TK_MODULES core ephemeris dynamics propagation targeting optimal descent sim io)
set(TK_PREVIOUS "")
add_library(targetkit_lib INTERFACE)
add_library(targetkit::targetkit ALIAS targetkit_lib)
foreach(mod IN LISTS TK_MODULES)
  file(GLOB_RECURSE mod_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${mod}/*.cpp)
  list(FILTER mod_src EXCLUDE REGEX "/(reference|mpi|optimization)/")
  if(mod_src)
    add_library(tk_${mod} STATIC ${mod_src})
    target_include_directories(tk_${mod} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_compile_definitions(tk_${mod} PUBLIC TARGETKIT_VERSION="${PROJECT_VERSION}")
    target_link_libraries(tk_${mod} PUBLIC Eigen3::Eigen fmt::fmt ${TK_PREVIOUS}
                          PRIVATE tk::erfa yaml-cpp nlohmann_json::nlohmann_json)
    target_compile_options(tk_${mod} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    target_link_libraries(targetkit_lib INTERFACE tk_${mod})
    list(APPEND TK_PREVIOUS tk_${mod})
  endif()
  file(GLOB_RECURSE ref_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${mod}/reference/*.cpp)
  if(ref_src)
    add_library(tk_${mod}_reference STATIC ${ref_src})
    target_link_libraries(tk_${mod}_reference PUBLIC tk_${mod} PkgConfig::IPOPT)
    target_compile_options(tk_${mod}_reference PRIVATE -Wall -Wextra)
  endif()
  file(GLOB_RECURSE opt_src CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/src/${mod}/optimization/*.cpp)
  if(opt_src)
    add_library(tk_${mod}_optimization STATIC ${opt_src})
    target_link_libraries(tk_${mod}_optimization PUBLIC tk_${mod} PkgConfig::IPOPT)
    target_compile_options(tk_${mod}_optimization PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    target_link_libraries(targetkit_lib INTERFACE tk_${mod}_optimization)
  endif()
endforeach()
# The scenario runs chain the targeter and its optimizer.
target_link_libraries(tk_io PUBLIC tk_targeting_optimization)
target_include_directories(targetkit_lib INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# result.json's scenario hash (SHA-256, io only).
target_link_libraries(tk_io PRIVATE OpenSSL::Crypto)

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
