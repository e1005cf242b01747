#!/usr/bin/env bash
# Installs what is needed, builds (Release), generates the TALOS kernels from the URDF and
# prints the kernel benchmark table (generated against reference). JSON: results/bench_kernels.json
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
mkdir -p results
build/bin/bench_kernels --benchmark_filter='^[a-z0-9_]+_(generated|reference)$' --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out=results/bench_kernels.json --benchmark_out_format=json > /dev/null
python3 tools/bench_table.py results/bench_kernels.json
