// Generated kernels against the reference implementation on TALOS, side by side in one run.
// Names: <kernel>_generated / <kernel>_reference, stable across versions.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "codegen/model_loader.hpp"
#include "codegen/reference.hpp"
#include "kernel_arguments.hpp"

namespace {

namespace robot = robots::talos;
using bench::Arguments;
using bench::generated;

const codegen::Reference& reference() {
  static const codegen::Reference ref(codegen::load_model(TALOS_URDF, codegen::load_options(TALOS_OPTIONS)));
  return ref;
}

void run_generated(benchmark::State& state, const std::string& kernel) {
  const auto& k = generated(kernel);
  Arguments args(k);
  for (auto _ : state) {
    k.call(args.in.data(), args.out.data());
    benchmark::DoNotOptimize(args.out[0][0]);
    benchmark::ClobberMemory();
  }
}

void run_reference(benchmark::State& state, const std::string& kernel) {
  Arguments args(generated(kernel));
  for (auto _ : state) {
    reference().evaluate(kernel, args.in, args.out);
    benchmark::DoNotOptimize(args.out[0][0]);
    benchmark::ClobberMemory();
  }
}

// Benchmark name -> kernel of the generated library.
const std::vector<std::pair<std::string, std::string>> kKernels = {
    {"rnea", "rnea"},
    {"crba", "crba"},
    {"forward_dynamics", "forward_dynamics"},
    {"rnea_derivatives", "rnea_derivatives"},
    {"forward_dynamics_derivatives", "forward_dynamics_derivatives"},
    {"contact_dynamics_2x6d", "contact_dynamics_feet_2x6d"},
    {"contact_dynamics_2x6d_derivatives", "contact_dynamics_derivatives_feet_2x6d"},
    {"impulse_dynamics", "impulse_dynamics_feet_2x6d"},
    {"fk", "forward_kinematics"},
    {"frame_jacobians", "frame_jacobians_local"},
    {"com", "center_of_mass"},
};

const bool registered = [] {
  for (const auto& [name, kernel] : kKernels) {
    benchmark::RegisterBenchmark((name + "_generated").c_str(), run_generated, kernel)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((name + "_reference").c_str(), run_reference, kernel)->Unit(benchmark::kMicrosecond);
  }
  // Every generated kernel, for profiling: --benchmark_filter=detail/
  for (const auto& k : robot::kernel_table)
    benchmark::RegisterBenchmark((std::string("detail/") + k.name).c_str(), run_generated, std::string(k.name))
        ->Unit(benchmark::kMicrosecond);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
