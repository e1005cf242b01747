# runtime/mpc: the task file, its phase timeline, the TALOS problem builder, the offline solve
# (talos_plan), the receding-horizon controller and bench_replan.
add_library(mpc_task STATIC src/task.cpp src/timeline.cpp)
target_include_directories(mpc_task PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mpc_task PUBLIC Eigen3::Eigen PRIVATE yaml-cpp fmt::fmt)
target_compile_definitions(mpc_task PUBLIC MPC_TASKS_DIR="${PROJECT_SOURCE_DIR}/models/talos/tasks")

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  add_executable(mpc_task_test tests/test_task.cpp tests/test_timeline.cpp)
  target_link_libraries(mpc_task_test PRIVATE mpc_task GTest::gtest_main)
  gtest_discover_tests(mpc_task_test TEST_PREFIX "mpc." DISCOVERY_TIMEOUT 60)
endif()
