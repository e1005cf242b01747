if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/oracles/CMakeLists.txt)
  add_subdirectory(oracles)
endif()
add_subdirectory(codegen)
