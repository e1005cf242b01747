#!/usr/bin/env bash
# Installs what is needed, builds (optimised, with debug info: the build tools/test.sh makes too, so
# the one does not rebuild the other's) and runs the main job: the closed-loop simulation of
# the paper's task (TALOS in ODE: a look at the targets with the head down, the stance planned
# for them, then the receding-horizon DDP replanning from the camera at frame rate). Writes
# results/paper/{stance.json, metrics.json, signals.csv, replans.csv, *.png} and prints the
# metrics.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j"$(nproc)"
build/bin/talos_sim --scenario paper --out results/paper
cat results/paper/metrics.json
