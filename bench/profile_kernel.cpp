// Calls one generated TALOS kernel a fixed number of times on bench_kernels' input state: a
// deterministic workload for instruction counts, e.g.
//   valgrind --tool=callgrind --toggle-collect='robots::talos::*' build/bin/profile_kernel -k rnea_derivatives
#include <CLI/CLI.hpp>
#include <cstdio>

#include "kernel_arguments.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Call one generated TALOS kernel repeatedly (for callgrind or perf)"};
  std::string name;
  int calls = 10;
  app.add_option("-k,--kernel", name, "kernel name, as in robots::talos::kernel_table")->required();
  app.add_option("-n,--calls", calls, "number of calls")->check(CLI::PositiveNumber)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const auto& k = bench::generated(name);
    bench::Arguments args(k);
    double sink = 0;
    for (int c = 0; c < calls; ++c) {
      k.call(args.in.data(), args.out.data());
      sink += args.out[0][0];
    }
    std::printf("%s: %d calls (checksum %.17g)\n", k.name, calls, sink);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "profile_kernel: %s\n", e.what());
    return 1;
  }
  return 0;
}
