# Simulator tests. sim_core_tests need only ODE and the drivers; sim_talos_tests need the
# generated TALOS library (a heavy build).
add_executable(sim_core_tests test_camera.cpp test_joint_drivers.cpp)
target_link_libraries(sim_core_tests PRIVATE sim_core fb_urdf GTest::gtest_main)
target_compile_definitions(sim_core_tests PRIVATE ${SIM_MODEL_PATH_DEFINITIONS}
  SIM_BUS_CONFIG="${PROJECT_SOURCE_DIR}/firmware_bridge/config/talos_can.yaml")
gtest_discover_tests(sim_core_tests TEST_PREFIX "sim." DISCOVERY_TIMEOUT 60)

add_executable(sim_talos_tests test_world.cpp test_stl_mesh.cpp test_free_floating.cpp test_contact_dynamics.cpp test_closed_loop.cpp
  test_policy_follower.cpp test_look_first.cpp)
target_link_libraries(sim_talos_tests PRIVATE sim_stance alloc_counter GTest::gtest_main)
target_compile_definitions(sim_talos_tests PRIVATE ${SIM_TASK_DIR_DEFINITION}
  SIM_BUS_CONFIG="${PROJECT_SOURCE_DIR}/firmware_bridge/config/talos_can.yaml")
gtest_discover_tests(sim_talos_tests TEST_PREFIX "sim." DISCOVERY_TIMEOUT 120)
