#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to every test: installs what is missing, builds the
# Release tree (GCC) and runs the whole suite, the contract and dashboard checks, then builds one
# clang tree with ASan+UBSan and libFuzzer coverage, fuzzes the request path in it and runs the
# suite again under the sanitizers. Each stage prints its time.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
t0=$start
stage_done() { echo "$1 stage: $(( $(date +%s) - t0 )) s"; t0=$(date +%s); }
bash scripts/install-deps.sh
stage_done "install"
jobs=$(nproc)
echo "== Release build and tests"
# Unity batches as scripts/serve.sh builds them, so the suite tests what serving runs.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCABLESSAIL_UNITY_BUILD=ON >/dev/null
cmake --build build -j"$jobs"
stage_done "release build"
(cd build && ctest --output-on-failure -j"$jobs")
stage_done "release tests"
echo "== Contract: Spectral, Redocly, ajv strict, openapi-typescript + tsc --strict (tools/contract)"
(cd tools/contract && npm ci --no-audit --no-fund >/dev/null)
node tools/contract/check.mjs build/cablessail
stage_done "contract"
echo "== Dashboard: npm ci, prettier --check, types + tsc --strict, vite build, Vitest, browser tests in chromium (web/)"
(cd web && npm ci --no-audit --no-fund >/dev/null && npm run format:check && npm run typecheck \
   && npx vite build >/dev/null && npx vitest run && node tests/browser/run.mjs ../build/cablessail)
stage_done "dashboard"
echo "== Sanitizers: one clang tree with ASan+UBSan and libFuzzer coverage (build-asan)"
# The fuzz target and the test suite share the instrumented libraries, so the request path is
# built once for both (it used to be two trees, a clang fuzz build and a GCC sanitizer build:
# two full builds of the libraries). Unity batches as in the Release stage; benchmarks are not built.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
      -DCABLESSAIL_SANITIZE=ON -DCABLESSAIL_FUZZ=ON -DCABLESSAIL_UNITY_BUILD=ON \
      -DCABLESSAIL_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"$jobs"
stage_done "sanitizer build"
echo "== libFuzzer smoke run of the request path (60 s; corpus tests/fuzz/corpus)"
FUZZ_BUILD_DIR=build-asan bash bench/fuzz.sh 60
stage_done "fuzz"
echo "== ASan+UBSan tests"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
   ctest --output-on-failure -j"$jobs")
stage_done "sanitizer tests"
echo "test command: $(( $(date +%s) - start )) s"
