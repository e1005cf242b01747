// The allocation tests' counter over a scope: counts the process's heap allocations
// (alloc_counter) with Eigen's malloc guard switched off as a second line of defence. Only for
// targets built with EIGEN_RUNTIME_NO_MALLOC and without NDEBUG (the guard is an eigen_assert).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "alloc_counter.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "the allocation test must be built with EIGEN_RUNTIME_NO_MALLOC"
#endif
#ifdef NDEBUG
#error "the allocation test must be built without NDEBUG (Eigen's guard is an eigen_assert)"
#endif

namespace test_support {

class NoMallocScope {
 public:
  NoMallocScope() : start_(alloc_count()) {
    Eigen::internal::set_is_malloc_allowed(false);
    arm_alloc_counter(true);
  }
  ~NoMallocScope() {
    arm_alloc_counter(false);
    Eigen::internal::set_is_malloc_allowed(true);
  }
  NoMallocScope(const NoMallocScope&) = delete;
  NoMallocScope& operator=(const NoMallocScope&) = delete;

  /// Allocations since the scope began.
  long count() const { return static_cast<long>(alloc_count() - start_); }

 private:
  std::uint64_t start_;
};

}  // namespace test_support
