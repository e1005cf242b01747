// Counts heap allocations of the whole process (malloc/calloc/realloc/aligned and every operator
// new, which glibc's libstdc++ routes through malloc) while armed. Link alloc_counter.cpp.
#pragma once
#include <cstdint>

namespace fb::test {
void arm_alloc_counter(bool on);
uint64_t alloc_count();
}  // namespace fb::test
