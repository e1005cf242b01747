# firmware_bridge: 1 kHz joint setpoint streaming over SocketCAN (issue 5). See docs/firmware_bridge.md.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SOCKETCAN REQUIRED IMPORTED_TARGET libsocketcan)

set(FB_INC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set(FB_CONFIG_DEFAULT ${CMAKE_CURRENT_SOURCE_DIR}/config/talos_can.yaml)

# The lock-free latest-value hand-off, header-only: the bridge's plan hand-off and the runtime's
# (runtime::io::LatestBox) are the one fb::TripleBuffer.
add_library(fb_triple_buffer INTERFACE)
target_include_directories(fb_triple_buffer INTERFACE ${FB_INC})

# Device-side core: plain C++, no heap, no exceptions, no OS calls (checked by fb_core_is_freestanding).
add_library(fb_core STATIC src/protocol.cpp src/joint_driver.cpp)
target_include_directories(fb_core PUBLIC ${FB_INC})
target_compile_options(fb_core PRIVATE -fno-exceptions -fno-rtti -Wconversion -Wshadow)

# Host side sources; built twice: shared-linked for host programs, and fully static for QEMU guests.
set(FB_HOST_SOURCES src/bus_config.cpp src/bus_budget.cpp src/bridge_model.cpp src/bridge.cpp
    src/event_log.cpp src/policy.cpp src/socketcan.cpp src/realtime.cpp src/loop.cpp src/vcan_setup.cpp src/candump.cpp src/plan_policy.cpp)
add_library(fb_host STATIC ${FB_HOST_SOURCES})
target_include_directories(fb_host PUBLIC ${FB_INC})
target_link_libraries(fb_host PUBLIC fb_core yaml-cpp fmt::fmt Threads::Threads PkgConfig::SOCKETCAN)

add_library(fb_urdf STATIC src/urdf_limits.cpp)
target_link_libraries(fb_urdf PUBLIC fb_host urdfdom::urdfdom_model)

# Static variant for guest binaries (no urdfdom: limits come from fb_export_limits' YAML).
find_library(FB_YAML_STATIC NAMES libyaml-cpp.a REQUIRED)
find_library(FB_SOCKETCAN_STATIC NAMES libsocketcan.a REQUIRED)
add_library(fb_host_static STATIC ${FB_HOST_SOURCES} src/protocol.cpp src/joint_driver.cpp)
target_include_directories(fb_host_static PUBLIC ${FB_INC} ${SOCKETCAN_INCLUDE_DIRS})
target_include_directories(fb_host_static SYSTEM PUBLIC $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(fb_host_static PUBLIC fmt::fmt-header-only ${FB_YAML_STATIC} ${FB_SOCKETCAN_STATIC} Threads::Threads)

add_executable(can_budget tools/can_budget.cpp)
target_link_libraries(can_budget PRIVATE fb_urdf CLI11::CLI11)
target_compile_definitions(can_budget PRIVATE TALOS_URDF_DEFAULT="${TALOS_URDF}")


add_executable(fb_candump_decode tools/fb_candump_decode.cpp)
target_link_libraries(fb_candump_decode PRIVATE fb_urdf CLI11::CLI11)
target_compile_definitions(fb_candump_decode PRIVATE TALOS_URDF_DEFAULT="${TALOS_URDF}")

add_executable(fb_bridge tools/fb_bridge.cpp)
target_link_libraries(fb_bridge PRIVATE fb_urdf CLI11::CLI11)
target_compile_definitions(fb_bridge PRIVATE TALOS_URDF_DEFAULT="${TALOS_URDF}")

add_executable(fb_export_limits tools/fb_export_limits.cpp)
target_link_libraries(fb_export_limits PRIVATE fb_urdf CLI11::CLI11)

# Joint limits for the static guest binaries, generated from the URDF (never copied into the repo).
set(FB_LIMITS_YAML ${CMAKE_CURRENT_BINARY_DIR}/talos_limits.yaml)
add_custom_command(OUTPUT ${FB_LIMITS_YAML}
  COMMAND fb_export_limits ${TALOS_URDF} -o ${FB_LIMITS_YAML}
  DEPENDS fb_export_limits ${TALOS_URDF}
  COMMENT "Exporting joint limits of ${TALOS_URDF}")
add_custom_target(fb_guest_data ALL DEPENDS ${FB_LIMITS_YAML})

set(FB_GUEST_KERNEL_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../build/guest-kernel" CACHE PATH
    "Debian kernel + CAN modules for the QEMU tests (filled by tools/setup.sh)")

# libFuzzer targets on both sides' frame decoders, built with clang (the project compiler is g++).
set(FB_FUZZ_HEADER ${CMAKE_CURRENT_BINARY_DIR}/fuzz_gen/fuzz_limits.hpp)
add_custom_command(OUTPUT ${FB_FUZZ_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/fuzz_gen
  COMMAND fb_export_limits --cpp ${TALOS_URDF} -o ${FB_FUZZ_HEADER}
  DEPENDS fb_export_limits ${TALOS_URDF})
find_program(FB_CLANGXX NAMES clang++ clang++-14)
set(FB_FUZZERS "")
if(FB_CLANGXX)
  set(FB_FUZZ_FLAGS -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
      -I${FB_INC} -I${CMAKE_CURRENT_BINARY_DIR}/fuzz_gen)
  set(S ${CMAKE_CURRENT_SOURCE_DIR}/src)
  foreach(side device host)
    set(srcs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${side}_decoder.cpp ${S}/protocol.cpp ${S}/joint_driver.cpp)
    if(side STREQUAL host)
      list(APPEND srcs ${S}/bridge.cpp ${S}/event_log.cpp ${S}/policy.cpp)
    endif()
    set(out ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/fb_fuzz_${side}_decoder)
    add_custom_command(OUTPUT ${out} COMMAND ${FB_CLANGXX} ${FB_FUZZ_FLAGS} ${srcs} -o ${out}
      DEPENDS ${srcs} ${FB_FUZZ_HEADER} COMMENT "clang++ libFuzzer: fb_fuzz_${side}_decoder")
    add_custom_target(fb_fuzz_${side}_decoder ALL DEPENDS ${out})
    list(APPEND FB_FUZZERS ${side})
  endforeach()
else()
  message(WARNING "firmware_bridge: clang++ not found; the libFuzzer targets are not built (tools/setup.sh installs clang)")
endif()

add_subdirectory(tests)

add_executable(bench_bridge bench/bench_bridge.cpp)
target_link_libraries(bench_bridge PRIVATE fb_urdf CLI11::CLI11 benchmark::benchmark)
target_compile_definitions(bench_bridge PRIVATE TALOS_URDF_DEFAULT="${TALOS_URDF}" FB_CONFIG_DEFAULT="${FB_CONFIG_DEFAULT}")
