# runtime/: the robot-independent optimal-control core (FDDP / box-FDDP over a shooting problem).
set(RUNTIME_CORE_SOURCES
  src/state.cpp
  src/action.cpp
  src/problem.cpp
  src/thread_pool.cpp
  src/boxqp.cpp
  src/fddp.cpp
  src/fddp_backward.cpp
  src/fddp_line_search.cpp
  src/box_fddp.cpp
  src/lq.cpp
  src/numdiff.cpp
  src/state_multibody.cpp
  src/multibody/robot_binding.cpp
  src/multibody/srdf_posture.cpp
  src/multibody/multibody_data.cpp
  src/multibody/activation.cpp
  src/multibody/cost_stack.cpp
  src/multibody/residuals_state.cpp
  src/multibody/residuals_frame.cpp
  src/multibody/residuals_contact.cpp
  src/multibody/residual_visual.cpp
  src/multibody/multibody_action.cpp
  src/multibody/contact_action.cpp
  src/multibody/contact_action_rk4.cpp
  src/multibody/impulse_action.cpp)
find_package(tinyxml2 REQUIRED)  # SRDF postures

add_library(runtime_core STATIC ${RUNTIME_CORE_SOURCES})
target_include_directories(runtime_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(runtime_core PUBLIC Eigen3::Eigen Threads::Threads fb_triple_buffer PRIVATE tinyxml2::tinyxml2)

# The same sources built with Eigen's malloc guard live (EIGEN_RUNTIME_NO_MALLOC in every TU and
# NDEBUG removed, because the guard is an eigen_assert). Linked only into the allocation test.
add_library(runtime_core_nomalloc STATIC ${RUNTIME_CORE_SOURCES})
target_include_directories(runtime_core_nomalloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(runtime_core_nomalloc PUBLIC Eigen3::Eigen Threads::Threads fb_triple_buffer PRIVATE tinyxml2::tinyxml2)
target_compile_definitions(runtime_core_nomalloc PUBLIC EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(runtime_core_nomalloc PUBLIC -UNDEBUG)

# The TALOS binding (RobotBinding from the generated robots::talos kernels), and its twin over the
# malloc-guarded core for the allocation test (EIGEN_RUNTIME_NO_MALLOC must agree in every TU).
if(TARGET robot_talos)
  foreach(core runtime_core runtime_core_nomalloc)
    string(REPLACE "runtime_core" "runtime_talos" lib ${core})
    add_library(${lib} STATIC src/talos/talos_binding.cpp)
    target_link_libraries(${lib} PUBLIC ${core} robot_talos)
  endforeach()
endif()

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  add_executable(runtime_tests
    tests/test_lq.cpp
    tests/test_nonlinear.cpp
    tests/test_boxqp.cpp
    tests/test_threads.cpp
    tests/test_numdiff.cpp
    tests/test_state_multibody.cpp
    tests/test_structured.cpp
    tests/test_yaw_moment.cpp)
  target_link_libraries(runtime_tests PRIVATE runtime_core GTest::gtest_main)
  gtest_discover_tests(runtime_tests TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 60)

  # The generated TALOS library (models/) is a heavy build: this test is its own target.
  if(TARGET robot_talos)
    add_executable(runtime_talos_state_test tests/test_talos_state.cpp)
    target_link_libraries(runtime_talos_state_test PRIVATE runtime_core robot_talos GTest::gtest_main)
    gtest_discover_tests(runtime_talos_state_test TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 60)
  endif()

  # The TALOS multibody layer: residuals and models against finite differences, ViSP, SRDF.
  if(TARGET runtime_talos)
    add_executable(runtime_talos_test tests/test_residuals_fd.cpp tests/test_talos_models.cpp
      tests/test_srdf_activations.cpp)
    target_link_libraries(runtime_talos_test PRIVATE runtime_talos GTest::gtest_main)
    target_compile_definitions(runtime_talos_test PRIVATE TALOS_SRDF="${TALOS_SHARED_DIR}/models/talos/talos.srdf")
    gtest_discover_tests(runtime_talos_test TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 60)

    add_executable(runtime_talos_alloc_test tests/test_talos_alloc.cpp)
    target_link_libraries(runtime_talos_alloc_test PRIVATE runtime_talos_nomalloc alloc_counter GTest::gtest_main)
    target_compile_definitions(runtime_talos_alloc_test PRIVATE TALOS_SRDF="${TALOS_SHARED_DIR}/models/talos/talos.srdf")
    gtest_discover_tests(runtime_talos_alloc_test TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 60)
  endif()

  # The visual-servoing residual against ViSP (libvisp-dev; skipped if it is not installed).
  # VISPConfig appends -fopenmp (and more) to CMAKE_CXX_FLAGS, which would switch on Eigen's
  # OpenMP GEMM (heap blocking buffers) in every runtime target, and sets CMAKE_CXX_STANDARD to
  # 17: keep the flags and the standard as they were.
  set(_visp_overrides CMAKE_CXX_FLAGS CMAKE_CXX_FLAGS_DEBUG CMAKE_CXX_STANDARD CMAKE_CXX_STANDARD_REQUIRED
      CMAKE_CXX_EXTENSIONS)
  foreach(v IN LISTS _visp_overrides)
    set(_before_visp_${v} "${${v}}")
  endforeach()
  find_package(VISP QUIET COMPONENTS visual_features)
  foreach(v IN LISTS _visp_overrides)
    set(${v} "${_before_visp_${v}}")
  endforeach()
  if(VISP_FOUND)
    add_executable(runtime_visp_test tests/test_visual_visp.cpp)
    target_include_directories(runtime_visp_test PRIVATE ${VISP_INCLUDE_DIRS})
    # ViSP 3.5's headers declare constructors as template-ids, which C++20 rejects.
    set_target_properties(runtime_visp_test PROPERTIES CXX_STANDARD 17)
    target_link_libraries(runtime_visp_test PRIVATE runtime_core ${VISP_LIBRARIES} GTest::gtest_main)
    gtest_discover_tests(runtime_visp_test TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 60)
  else()
    message(WARNING "ViSP not found: runtime_visp_test (visual residual vs ViSP) is not built")
  endif()

  add_executable(runtime_alloc_test tests/test_alloc.cpp)
  target_link_libraries(runtime_alloc_test PRIVATE runtime_core_nomalloc alloc_counter GTest::gtest_main)
  gtest_discover_tests(runtime_alloc_test TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 60)
endif()

add_executable(bench_solver bench/bench_solver.cpp)
target_link_libraries(bench_solver PRIVATE runtime_core benchmark::benchmark)
target_include_directories(bench_solver PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)  # test_problems.hpp

# FDDP on TALOS (the generated kernels): per-iteration phases, 1 and 2 threads.
if(TARGET runtime_talos)
  add_executable(bench_ddp bench/bench_ddp.cpp)
  target_include_directories(bench_ddp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(bench_ddp PRIVATE runtime_talos benchmark::benchmark)
  target_compile_definitions(bench_ddp PRIVATE TALOS_SRDF="${TALOS_SHARED_DIR}/models/talos/talos.srdf")
endif()

# The task timeline, the TALOS problem builder, the receding-horizon controller and talos_plan.
option(RUNTIME_WITH_MPC "Build runtime/mpc (OFF: the core and the multibody layer alone)" ON)
if(RUNTIME_WITH_MPC AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mpc/CMakeLists.txt)
  add_subdirectory(mpc)
endif()
