#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a running service: installs what is missing,
# builds only the server (tests and benchmarks off, in build-serve/) and the dashboard (web/), starts `cablessail serve` on
# 127.0.0.1:8080 with its SQLite file, and shows it answering.
# The server keeps running in the background; its log is in cablessail.log, its pid in cablessail.pid.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/install-deps.sh --serve
# The dashboard served at / (web/dist, found by the server beside its build directory), built
# beside the C++ build: it is mostly waiting for npm. Only the bundle: the type check
# (`npm run build` = tsc + vite) is the test command's job.
(cd web && npm ci --no-audit --no-fund >/dev/null && npx vite build >/dev/null) &
web_build=$!
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Ninja and unity batches: 254 s -> ~130 s for the server on 2 cores (docs/design.md).
if [ -f build-serve/CMakeCache.txt ] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' build-serve/CMakeCache.txt; then
  rm -rf build-serve  # configured by an older serve.sh with another generator
fi
cmake -G Ninja -S . -B build-serve -DCMAKE_BUILD_TYPE=Release -DCABLESSAIL_BUILD_TESTS=OFF \
      -DCABLESSAIL_BUILD_BENCH=OFF -DCABLESSAIL_UNITY_BUILD=ON "${launcher[@]}" >/dev/null
cmake --build build-serve -j"$(nproc)" --target cablessail
wait "$web_build"
port=${CABLESSAIL_PORT:-8080}
if [ -f cablessail.pid ] && kill -0 "$(cat cablessail.pid)" 2>/dev/null; then
  echo "serve: stopping the previous server (pid $(cat cablessail.pid))"
  kill "$(cat cablessail.pid)"; sleep 1
fi
nohup build-serve/cablessail serve --db "${CABLESSAIL_DB:-cablessail.db}" --port "$port" >cablessail.log 2>&1 &
echo $! > cablessail.pid
for _ in $(seq 50); do
  curl -sf "http://127.0.0.1:$port/healthz" >/dev/null 2>&1 && break
  sleep 0.1
done
echo "GET /healthz:"; curl -sf "http://127.0.0.1:$port/healthz"; echo
echo "GET /v1/kinds:"; curl -sf "http://127.0.0.1:$port/v1/kinds"; echo
echo "GET / (the dashboard): $(curl -s -o /dev/null -w '%{http_code} %{content_type}' "http://127.0.0.1:$port/")"
echo "cablessail is serving on http://127.0.0.1:$port (pid $(cat cablessail.pid), log cablessail.log;"\
     "$(( $(date +%s) - start )) s from start to serving)"
