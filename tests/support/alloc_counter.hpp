// Counts the heap allocations of the whole process while armed: the malloc family and every
// operator new are replaced in the executable that links this library (interposing glibc's, so
// calls from libstdc++, Eigen and every thread are seen) and forward to glibc's __libc_* entries.
#pragma once

#include <cstdint>

namespace test_support {
void arm_alloc_counter(bool on);
std::uint64_t alloc_count();
}  // namespace test_support
