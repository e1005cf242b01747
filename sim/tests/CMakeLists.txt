# Simulator tests. sim_core_tests need only ODE and the drivers; sim_talos_tests need the
# generated TALOS library (a heavy build).
add_executable(sim_core_tests test_camera.cpp test_joint_drivers.cpp)
target_link_libraries(sim_core_tests PRIVATE sim_core fb_urdf GTest::gtest_main)
target_compile_definitions(sim_core_tests PRIVATE ${SIM_MODEL_PATH_DEFINITIONS}
  SIM_BUS_CONFIG="${PROJECT_SOURCE_DIR}/firmware_bridge/config/talos_can.yaml")
gtest_discover_tests(sim_core_tests TEST_PREFIX "sim." DISCOVERY_TIMEOUT 60)

add_executable(sim_talos_tests test_world.cpp test_stl_mesh.cpp test_free_floating.cpp test_contact_dynamics.cpp test_closed_loop.cpp
  test_policy_follower.cpp test_look_first.cpp test_stance_file.cpp)
target_link_libraries(sim_talos_tests PRIVATE sim_stance alloc_counter GTest::gtest_main)
target_compile_definitions(sim_talos_tests PRIVATE ${SIM_TASK_DIR_DEFINITION}
  SIM_BUS_CONFIG="${PROJECT_SOURCE_DIR}/firmware_bridge/config/talos_can.yaml")
gtest_discover_tests(sim_talos_tests TEST_PREFIX "sim." DISCOVERY_TIMEOUT 120)

# talos_sim's look-first stance (the default) end to end, cut at 1 s: stance.json and the run's hand target and
# target estimate; then the same run from that stance.json (--stance-from), which must repeat it to the bit
# (one candidate: two whole plans, about 40 s).
set(LOOK_RUN_ARGS --scenario paper --target-shift 0.1 0 0 --duration 1 --output-latency-ms 10 --no-plots)
string(JOIN " " LOOK_RUN_ARGS ${LOOK_RUN_ARGS})
add_test(NAME sim.talos_sim.look_first_outputs
         COMMAND sh -c "rm -rf \"$1\" \"$1_from\" && \"$0\" ${LOOK_RUN_ARGS} --hand-offsets 0.12 -0.08 --out \"$1\" > /dev/null && \"$0\" ${LOOK_RUN_ARGS} --stance-from \"$1/stance.json\" --out \"$1_from\" > /dev/null && \"$2\" \"$3\" \"$1\" --stance-from-run \"$1_from\""
                 $<TARGET_FILE:talos_sim> ${CMAKE_CURRENT_BINARY_DIR}/test_look_first_outputs ${PLOT_PYTHON}
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_look_first_outputs.py)
set_tests_properties(sim.talos_sim.look_first_outputs PROPERTIES TIMEOUT 240)
