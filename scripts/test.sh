#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to every test: installs what is missing, builds the
# Release tree and runs the whole suite, then builds the ASan+UBSan tree and runs it again.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)
echo "== Release build and tests"
# Unity batches as scripts/serve.sh builds them, so the suite tests what serving runs; the
# sanitizer stage below builds one object per file.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCABLESSAIL_UNITY_BUILD=ON >/dev/null
cmake --build build -j"$jobs"
(cd build && ctest --output-on-failure -j"$jobs")
echo "== Contract: Spectral, Redocly, ajv strict, openapi-typescript + tsc --strict (tools/contract)"
t0=$(date +%s)
(cd tools/contract && npm ci --no-audit --no-fund >/dev/null)
node tools/contract/check.mjs build/cablessail
echo "contract stage: $(( $(date +%s) - t0 )) s"
echo "== Dashboard: npm ci, prettier --check, types + tsc --strict, vite build, Vitest, browser tests in chromium (web/)"
t0=$(date +%s)
(cd web && npm ci --no-audit --no-fund >/dev/null && npm run format:check && npm run typecheck \
   && npx vite build >/dev/null && npx vitest run && node tests/browser/run.mjs ../build/cablessail)
echo "dashboard stage: $(( $(date +%s) - t0 )) s"
echo "== libFuzzer smoke run of the request path (60 s; corpus tests/fuzz/corpus)"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
      -DCABLESSAIL_FUZZ=ON -DCABLESSAIL_BUILD_TESTS=OFF -DCABLESSAIL_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j"$jobs" --target fuzz_request
bash bench/fuzz.sh 60
echo "== ASan+UBSan build and tests"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCABLESSAIL_SANITIZE=ON \
      -DCABLESSAIL_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"$jobs"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
   ctest --output-on-failure -j"$jobs")
