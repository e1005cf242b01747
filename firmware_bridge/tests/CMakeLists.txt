set(FB_TEST_DEFS TALOS_URDF="${TALOS_URDF}" FB_CONFIG="${FB_CONFIG_DEFAULT}"
    FB_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../config" FB_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

add_executable(fb_unit_tests test_fixed_point.cpp test_protocol.cpp test_joint_driver.cpp test_config_budget.cpp
               test_bridge.cpp test_candump.cpp test_plan_policy.cpp)
target_link_libraries(fb_unit_tests PRIVATE fb_urdf alloc_counter GTest::gtest_main)
target_compile_definitions(fb_unit_tests PRIVATE ${FB_TEST_DEFS})
add_dependencies(fb_unit_tests can_budget fb_candump_decode fb_bridge)  # the tests run these tools
gtest_discover_tests(fb_unit_tests TEST_PREFIX "fb." DISCOVERY_TIMEOUT 30)

add_test(NAME fb.core_is_freestanding
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../tools/check_freestanding.sh $<TARGET_FILE:fb_core>)

# Socket-level tests: statically linked, booted in QEMU with a Debian kernel and vcan. The guest is
# emulated (TCG), so its wall time follows the host's load: 125 s here idle, over 170 s on a loaded
# CI machine whose calibration workload ran 3x slower. The timeouts leave room for 3x that.
add_executable(fb_guest_tests guest/fb_guest_tests.cpp)
target_link_libraries(fb_guest_tests PRIVATE fb_host_static CLI11::CLI11 GTest::gtest)
target_link_options(fb_guest_tests PRIVATE -static)
add_dependencies(fb_guest_tests fb_guest_data)
add_test(NAME fb.qemu.guest_tests
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../tools/qemu_run.sh --kernel-dir ${FB_GUEST_KERNEL_DIR} --timeout 420 --icount 0
                 --host-calibrate --file ${FB_CONFIG_DEFAULT} --file ${FB_LIMITS_YAML}
                 -- $<TARGET_FILE:fb_guest_tests> --create-vcan --gtest_filter=Guest.*)
set_tests_properties(fb.qemu.guest_tests PROPERTIES TIMEOUT 450)
# Classic CAN through a real controller driver: two emulated SJA1000 (kvaser_pci) on one QEMU bus.
add_test(NAME fb.qemu.kvaser_classic
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../tools/qemu_run.sh --kernel-dir ${FB_GUEST_KERNEL_DIR} --timeout 300
                 --icount 0 --kvaser 2 --file ${CMAKE_CURRENT_SOURCE_DIR}/../config/test_classic_kvaser.yaml
                 --file ${FB_LIMITS_YAML} -- $<TARGET_FILE:fb_guest_tests> --kvaser --gtest_filter=Kvaser.*)
set_tests_properties(fb.qemu.kvaser_classic PROPERTIES TIMEOUT 330)

# Fuzzers: a bounded deterministic run each; a property violation traps and fails the test.
if(FB_FUZZERS)
  foreach(side ${FB_FUZZERS})
    add_test(NAME fb.fuzz.${side}_decoder
             COMMAND ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/fb_fuzz_${side}_decoder -runs=400000 -seed=1 -max_len=80)
    set_tests_properties(fb.fuzz.${side}_decoder PROPERTIES TIMEOUT 120)
  endforeach()
else()
  add_test(NAME fb.fuzz.missing_clang COMMAND ${CMAKE_COMMAND} -E echo "clang++ missing: fuzzers not built")
  set_tests_properties(fb.fuzz.missing_clang PROPERTIES WILL_FAIL TRUE)
endif()
# The runner itself: a guest that never reports (killed by the timeout mid-run) must fail with 125.
# The guest runs the whole guest suite (minutes): on a fast host it boots within the 4 s, and
# without its configuration files it reported at once (exit 3).
add_test(NAME fb.qemu.silent_guest_fails
         COMMAND sh -c "\"$0\" --kernel-dir \"$1\" --timeout 4 --file \"$3\" --file \"$4\" -- \"$2\" --create-vcan --gtest_filter=Guest.* > /dev/null 2>&1; rc=$?; echo \"qemu_run exit $rc\"; test $rc -eq 125"
                 ${CMAKE_CURRENT_SOURCE_DIR}/../tools/qemu_run.sh ${FB_GUEST_KERNEL_DIR} $<TARGET_FILE:fb_guest_tests>
                 ${FB_CONFIG_DEFAULT} ${FB_LIMITS_YAML})
set_tests_properties(fb.qemu.silent_guest_fails PROPERTIES TIMEOUT 30)
