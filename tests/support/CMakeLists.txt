# Allocation counting for the "no heap in the hot loop" tests of every part.
add_library(alloc_counter STATIC alloc_counter.cpp)
target_include_directories(alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
