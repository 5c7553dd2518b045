#!/usr/bin/env bash
# Configures and builds into build/ (Release) and leaves the executable at build/cablessail.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
