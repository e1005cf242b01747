# Generated kernel libraries, one per robot: the build runs robot_codegen on the URDF and the
# robot's options; the sources live in the build tree only.
set(ROBOT_KERNEL_SHARDS 6 CACHE STRING "Source files the straight-line kernels of a robot are spread over")

# add_robot_kernels(<name> <urdf> <options.yaml>) -> static library robot_<name>
function(add_robot_kernels name urdf options)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set(shards)
  math(EXPR last "${ROBOT_KERNEL_SHARDS} - 1")
  foreach(i RANGE 0 ${last})
    list(APPEND shards ${out}/src/kernels_${i}.cpp)
  endforeach()
  set(sources ${out}/src/composites.cpp ${shards})
  add_custom_command(
    OUTPUT ${sources} ${out}/include/robots/${name}/kernels.hpp
    COMMAND robot_codegen --urdf ${urdf} --options ${options} --out ${out} --shards ${ROBOT_KERNEL_SHARDS}
    DEPENDS robot_codegen ${urdf} ${options}
    COMMENT "Generating ${name} kernels from ${urdf}"
    VERBATIM)
  add_library(robot_${name} STATIC ${sources})
  target_include_directories(robot_${name} PUBLIC ${out}/include)
  target_link_libraries(robot_${name} PUBLIC codegen_support)
  # Straight-line code: errno-free math lets sqrt inline; no fast-math, results stay IEEE.
  target_compile_options(robot_${name} PRIVATE -fno-math-errno)
  # SLP vectorisation of the scalar straight-line kernels mostly adds shuffles: without it they
  # run 2-6% faster (rnea_derivatives, forward dynamics and contact kernels on TALOS).
  set_source_files_properties(${shards} PROPERTIES COMPILE_OPTIONS -fno-tree-slp-vectorize)
  set_property(TARGET robot_${name} PROPERTY ROBOT_URDF ${urdf})
  set_property(TARGET robot_${name} PROPERTY ROBOT_OPTIONS ${options})
endfunction()

add_robot_kernels(talos ${TALOS_URDF} ${CMAKE_CURRENT_SOURCE_DIR}/talos/options.yaml)
foreach(robot arm7 quadruped)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${robot}/${robot}.urdf AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${robot}/options.yaml)
    add_robot_kernels(${robot} ${CMAKE_CURRENT_SOURCE_DIR}/${robot}/${robot}.urdf ${CMAKE_CURRENT_SOURCE_DIR}/${robot}/options.yaml)
  endif()
endforeach()
