cmake_minimum_required(VERSION 3.25)
project(talos_mpc VERSION 0.1.0 LANGUAGES C CXX)  # C: SUNDIALS' config looks for OpenMP_C

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# RelWithDebInfo keeps the optimisation level of Release so timing tests and profiles mean something.
string(REPLACE "-O2" "-O3" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

# ccache, with the paths below the source tree hashed as relative ones: a clone in another folder
# (CI's) hits what this machine's earlier builds compiled. A hit's debug info names the folder
# of the build that compiled it.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(ccache_launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1 ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${ccache_launcher})
  set(CMAKE_C_COMPILER_LAUNCHER ${ccache_launcher})
endif()

# The robot computer is x86-64 with AVX2/FMA; -DTALOS_PORTABLE=ON builds for any x86-64.
option(TALOS_PORTABLE "Build for generic x86-64 instead of x86-64-v3 (AVX2/FMA)" OFF)
if(NOT TALOS_PORTABLE)
  add_compile_options(-march=x86-64-v3)
endif()
add_compile_options(-Wall -Wextra)

set(TALOS_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Read-only shared inputs (robot models, seed paper)")
set(TALOS_URDF "${TALOS_SHARED_DIR}/models/talos/talos_reduced.urdf" CACHE FILEPATH "URDF the TALOS kernels are generated from")
get_filename_component(TALOS_SHARED_DIR "${TALOS_SHARED_DIR}" ABSOLUTE)
get_filename_component(TALOS_URDF "${TALOS_URDF}" ABSOLUTE)
if(NOT EXISTS "${TALOS_URDF}")
  message(FATAL_ERROR "TALOS_URDF=${TALOS_URDF} does not exist (set -DTALOS_URDF=... or -DTALOS_SHARED_DIR=...)")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
# The plotting scripts need Debian's python3 with python3-matplotlib; a python3 earlier in PATH
# (pyenv's, a venv's) may not have it.
find_program(PLOT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PLOT_PYTHON)
  set(PLOT_PYTHON python3)
endif()

enable_testing()
include(GoogleTest)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

add_subdirectory(codegen)
add_subdirectory(models)
# Dependency order: the runtime hands values over through firmware_bridge's TripleBuffer, and the
# simulator runs firmware_bridge's joint drivers and the runtime's controller.
foreach(part firmware_bridge runtime sim)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
add_subdirectory(tests)
add_subdirectory(bench)
