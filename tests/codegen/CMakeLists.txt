# Kernel tests, compiled once per robot against that robot's generated library and checked
# against the reference implementation loaded from the same URDF and options.
function(add_kernel_tests robot)
  get_target_property(urdf robot_${robot} ROBOT_URDF)
  get_target_property(options robot_${robot} ROBOT_OPTIONS)
  set(target kernels_${robot}_test)
  add_executable(${target} generated_vs_reference_test.cpp derivatives_test.cpp identities_test.cpp
                           dart_agreement_test.cpp)
  target_link_libraries(${target} PRIVATE robot_${robot} codegen_core dart_oracle GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    ROBOT_HEADER="robots/${robot}/kernels.hpp" ROBOT_NS=robots::${robot}
    ROBOT_URDF="${urdf}" ROBOT_OPTIONS="${options}")
  gtest_discover_tests(${target} TEST_PREFIX "${robot}." DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

foreach(robot talos arm7 quadruped)
  if(TARGET robot_${robot})
    add_kernel_tests(${robot})
  endif()
endforeach()

add_executable(codegen_errors_test codegen_errors_test.cpp)
target_link_libraries(codegen_errors_test PRIVATE GTest::gtest_main)
target_compile_definitions(codegen_errors_test PRIVATE ROBOT_CODEGEN="$<TARGET_FILE:robot_codegen>")
add_dependencies(codegen_errors_test robot_codegen)
gtest_discover_tests(codegen_errors_test DISCOVERY_TIMEOUT 60)
