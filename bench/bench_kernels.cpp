// Generated kernels against the reference implementation on TALOS, side by side in one run.
// Names: <kernel>_generated / <kernel>_reference, stable across versions.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "codegen/model_loader.hpp"
#include "codegen/reference.hpp"
#include "robots/talos/kernels.hpp"

namespace {

namespace robot = robots::talos;

const codegen::Reference& reference() {
  static const codegen::Reference ref(codegen::load_model(TALOS_URDF, codegen::load_options(TALOS_OPTIONS)));
  return ref;
}

const codegen::support::KernelInfo& generated(const std::string& name) {
  for (const auto& k : robot::kernel_table)
    if (name == k.name) return k;
  throw std::invalid_argument(name);
}

// One fixed random state; arrays named like the kernel parameters.
struct Arguments {
  std::vector<std::vector<double>> storage;
  std::vector<const double*> in;
  std::vector<double*> out;

  explicit Arguments(const codegen::support::KernelInfo& k) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < k.n_inputs; ++i) {
      std::vector<double> x(k.input_sizes[i]);
      for (auto& e : x) e = u(rng);
      const std::string name = k.input_names[i];
      if (name == "q") {
        Eigen::Quaterniond quat(1 + 0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
        quat.normalize();
        x[3] = quat.x(), x[4] = quat.y(), x[5] = quat.z(), x[6] = quat.w();
        for (int j = 0; j < robot::nj; ++j)
          x[7 + j] = 0.5 * (robot::joint_lower[j] + robot::joint_upper[j]) +
                     0.4 * u(rng) * (robot::joint_upper[j] - robot::joint_lower[j]);
      }
      if (name == "gains") x = {40.0, 12.0};
      if (name == "restitution") x = {0.0};
      storage.push_back(std::move(x));
    }
    for (int o = 0; o < k.n_outputs; ++o) storage.emplace_back(k.output_sizes[o]);
    for (int i = 0; i < k.n_inputs; ++i) in.push_back(storage[i].data());
    for (int o = 0; o < k.n_outputs; ++o) out.push_back(storage[k.n_inputs + o].data());
  }
};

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
