# runtime/mpc: the task file, its phase timeline, the TALOS problem builder, the offline solve
# (talos_plan), the receding-horizon controller and bench_replan.
add_library(mpc_task STATIC src/task.cpp src/timeline.cpp)
target_include_directories(mpc_task PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mpc_task PUBLIC Eigen3::Eigen runtime_core PRIVATE yaml-cpp fmt::fmt)  # runtime_core: the Integrator
# The task files' folder, for the tests and the benchmark that read it: the libraries' compile
# lines then do not name the checkout's folder (ccache's direct mode hits in another clone).
set(MPC_TASKS_DIR_DEFINITION MPC_TASKS_DIR="${PROJECT_SOURCE_DIR}/models/talos/tasks")

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  add_executable(mpc_task_test tests/test_task.cpp tests/test_timeline.cpp)
  target_link_libraries(mpc_task_test PRIVATE mpc_task GTest::gtest_main)
  target_compile_definitions(mpc_task_test PRIVATE ${MPC_TASKS_DIR_DEFINITION})
  gtest_discover_tests(mpc_task_test TEST_PREFIX "mpc." DISCOVERY_TIMEOUT 60)
endif()

# The TALOS layer needs the generated kernels and the runtime's multibody binding.
if(NOT TARGET runtime_talos)
  message(STATUS "runtime/mpc: runtime_talos not defined; only the task loader is built")
  return()
endif()

add_library(mpc STATIC src/quasi_static.cpp src/task_models.cpp src/offline_plan.cpp src/plan_metrics.cpp
                       src/receding_horizon.cpp src/camera_pose_history.cpp src/planned_controller.cpp
                       src/target_shift_fit.cpp src/reference_replanner.cpp src/hand_point_choice.cpp
                       src/target_look.cpp)
target_link_libraries(mpc PUBLIC mpc_task runtime_talos robot_talos PRIVATE fmt::fmt)

add_executable(talos_plan apps/talos_plan.cpp)
target_link_libraries(talos_plan PRIVATE mpc CLI11::CLI11 fmt::fmt)
target_compile_definitions(talos_plan PRIVATE MPC_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plot_plan.py"
  PLOT_PYTHON="${PLOT_PYTHON}")

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  add_executable(mpc_talos_test tests/test_quasi_static.cpp tests/test_receding_horizon.cpp
                                tests/test_receding_horizon_whole_task.cpp tests/test_camera_pose_history.cpp
                                tests/test_target_shift_fit.cpp tests/test_plan_metrics.cpp
                                tests/test_hand_point_choice.cpp)
  target_link_libraries(mpc_talos_test PRIVATE mpc GTest::gtest_main)
  target_compile_definitions(mpc_talos_test PRIVATE ${MPC_TASKS_DIR_DEFINITION})
  gtest_discover_tests(mpc_talos_test TEST_PREFIX "mpc." DISCOVERY_TIMEOUT 120)

  add_executable(mpc_replan_alloc_test tests/test_replan_alloc.cpp)
  target_link_libraries(mpc_replan_alloc_test PRIVATE mpc alloc_counter GTest::gtest_main)
  target_compile_definitions(mpc_replan_alloc_test PRIVATE ${MPC_TASKS_DIR_DEFINITION})
  gtest_discover_tests(mpc_replan_alloc_test TEST_PREFIX "mpc." DISCOVERY_TIMEOUT 120)
  # talos_plan end to end: its metrics.json, trajectory.csv and plots for the paper task.
  add_test(NAME mpc.talos_plan.paper_outputs
           COMMAND sh -c "rm -rf \"$2\" && \"$0\" --task \"$1\" --out \"$2\" > /dev/null && \"$3\" \"$4\" \"$2\""
                   $<TARGET_FILE:talos_plan> ${PROJECT_SOURCE_DIR}/models/talos/tasks/paper.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/test_plan_outputs ${PLOT_PYTHON}
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_plan_outputs.py)
  set_tests_properties(mpc.talos_plan.paper_outputs PROPERTIES TIMEOUT 120)
endif()

add_executable(bench_replan bench/bench_replan.cpp)
target_link_libraries(bench_replan PRIVATE mpc benchmark::benchmark)
target_compile_definitions(bench_replan PRIVATE ${MPC_TASKS_DIR_DEFINITION})
