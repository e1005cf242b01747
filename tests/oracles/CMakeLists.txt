# DART 6.12 as an independent dynamics oracle; tests only, never linked into the runtime.
find_package(DART 6.12 REQUIRED COMPONENTS utils-urdf CONFIG)
find_package(tinyxml2 REQUIRED CONFIG)  # a dependency of DART's utils; used to strip geometry

# Debian's DART is built for baseline x86-64 (Eigen: 16-byte alignment, plain malloc). Code that
# includes DART headers must match, or DART's objects change layout and Eigen heap arrays are
# freed by the wrong allocator (measured: segfault on the first Skeleton call with -mavx). So the
# targets of this directory drop the project's -march/AVX flags, and dart_oracle is a shared
# library with hidden symbols whose header passes only raw doubles (see dart_oracle.hpp), so
# AVX-built tests can link it safely.
get_directory_property(_oracle_opts COMPILE_OPTIONS)
list(FILTER _oracle_opts EXCLUDE REGEX "^-march=|^-mavx|^-mfma")
set_directory_properties(PROPERTIES COMPILE_OPTIONS "${_oracle_opts}")

add_library(dart_oracle SHARED dart_oracle.cpp)
target_include_directories(dart_oracle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dart_oracle PUBLIC Eigen3::Eigen PRIVATE dart dart-utils-urdf tinyxml2::tinyxml2)
set_target_properties(dart_oracle PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

if(NOT DEFINED TALOS_URDF)  # normally set by the top-level CMakeLists
  set(TALOS_URDF "${CMAKE_CURRENT_SOURCE_DIR}/../../../shared/models/talos/talos_reduced.urdf"
      CACHE FILEPATH "URDF the TALOS kernels are generated from")
  get_filename_component(TALOS_URDF "${TALOS_URDF}" ABSOLUTE)
endif()
get_filename_component(_oracle_models_dir "${CMAKE_CURRENT_SOURCE_DIR}/../../models" ABSOLUTE)

# The test uses DART directly (skeleton()), so it is built like DART, as this directory is.
add_executable(dart_oracle_test dart_oracle_test.cpp)
target_link_libraries(dart_oracle_test PRIVATE dart_oracle dart urdfdom::urdfdom_model GTest::gtest_main)
target_compile_definitions(dart_oracle_test PRIVATE
  TALOS_URDF_PATH="${TALOS_URDF}"
  ARM7_URDF_PATH="${_oracle_models_dir}/arm7/arm7.urdf"
  QUADRUPED_URDF_PATH="${_oracle_models_dir}/quadruped/quadruped.urdf")
gtest_discover_tests(dart_oracle_test DISCOVERY_TIMEOUT 60)

# Uses the oracle from code built with AVX, as the generator's tests will (no DART header here).
add_executable(dart_oracle_avx_test dart_oracle_avx_test.cpp)
target_compile_options(dart_oracle_avx_test PRIVATE -march=x86-64-v3)
target_link_libraries(dart_oracle_avx_test PRIVATE dart_oracle GTest::gtest_main)
target_compile_definitions(dart_oracle_avx_test PRIVATE
  QUADRUPED_URDF_PATH="${_oracle_models_dir}/quadruped/quadruped.urdf")
gtest_discover_tests(dart_oracle_avx_test DISCOVERY_TIMEOUT 60)
