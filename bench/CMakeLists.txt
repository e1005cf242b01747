add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE robot_talos codegen_core benchmark::benchmark)
get_target_property(talos_options robot_talos ROBOT_OPTIONS)
target_compile_definitions(bench_kernels PRIVATE TALOS_URDF="${TALOS_URDF}" TALOS_OPTIONS="${talos_options}")

add_executable(profile_kernel profile_kernel.cpp)
target_link_libraries(profile_kernel PRIVATE robot_talos CLI11::CLI11)
