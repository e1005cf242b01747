// One fixed random state for a kernel of the generated TALOS library, shared by the benchmark
// and the profiling driver so that both measure the same inputs.
#pragma once

#include <Eigen/Geometry>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "robots/talos/kernels.hpp"

namespace bench {

namespace robot = robots::talos;

// Arrays named like the kernel parameters.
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

// The generated kernel named `name`; throws std::invalid_argument if there is none.
inline const codegen::support::KernelInfo& generated(const std::string& name) {
  for (const auto& k : robot::kernel_table)
    if (name == k.name) return k;
  std::string names;
  for (const auto& k : robot::kernel_table) names += (names.empty() ? "" : ", ") + std::string(k.name);
  throw std::invalid_argument("no generated kernel named '" + name + "' (the kernels: " + names + ")");
}

}  // namespace bench
