set(FB_TEST_DEFS TALOS_URDF="${TALOS_URDF}" FB_CONFIG="${FB_CONFIG_DEFAULT}"
    FB_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../config" FB_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

add_executable(fb_unit_tests test_fixed_point.cpp test_protocol.cpp test_joint_driver.cpp test_config_budget.cpp
               test_bridge.cpp alloc_counter.cpp)
target_link_libraries(fb_unit_tests PRIVATE fb_urdf GTest::gtest_main)
target_compile_definitions(fb_unit_tests PRIVATE ${FB_TEST_DEFS})
gtest_discover_tests(fb_unit_tests TEST_PREFIX "fb." DISCOVERY_TIMEOUT 30)
