// A uniform description of every kernel, generated or reference, so that tests and tools
// can loop over all of them by name.
#pragma once

#include <array>

namespace codegen::support {

inline constexpr int kMaxKernelArrays = 8;

struct KernelInfo {
  const char* name;
  int n_inputs;
  std::array<const char*, kMaxKernelArrays> input_names;
  std::array<int, kMaxKernelArrays> input_sizes;
  int n_outputs;
  std::array<const char*, kMaxKernelArrays> output_names;
  std::array<int, kMaxKernelArrays> output_sizes;
  void (*call)(const double* const* inputs, double* const* outputs);
};

}  // namespace codegen::support
