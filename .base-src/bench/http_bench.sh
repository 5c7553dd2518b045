#!/usr/bin/env bash
# Service benchmarks of issue 2 on this machine (needs wrk and a Release build):
#   1. GET /v1/jobs/{id} at 32 connections (target >= 5,000 req/s, p99 < 10 ms)
#   2. POST /v1/jobs of a small poly_fit at 32 connections (target >= 1,000 jobs/s accepted)
#   3. submit-to-succeeded latency of a small poly_fit (target median < 20 ms)
#   4. with 100,000 stored jobs: server RSS (< 100 MB) and GET /v1/jobs?limit=100 (< 20 ms)
# wrk runs one thread: on this 2-core machine a second wrk thread takes a core from the server.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/cablessail
tool=build/bench_api_http
duration=${BENCH_DURATION:-10s}
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT

start_server() {  # db, extra args...
  local db=$1; shift
  "$bin" serve --db "$db" --port 0 "$@" >"$work/server.out" 2>"$work/server.err" &
  server_pid=$!
  for _ in $(seq 100); do
    grep -q listening "$work/server.out" 2>/dev/null && break
    sleep 0.05
  done
  port=$(sed -n 's/.*http:\/\/127.0.0.1:\([0-9]*\).*/\1/p' "$work/server.out")
}
stop_server() { kill "$server_pid"; wait "$server_pid" 2>/dev/null || true; }
rss_mb() { awk '/VmRSS/ {printf "%.1f", $2/1024}' "/proc/$server_pid/status"; }

echo "== 1. GET /v1/jobs/{id}, 32 connections, $duration"
start_server "$work/a.db"
id=$(curl -s -X POST "http://127.0.0.1:$port/v1/jobs" -H 'Content-Type: application/json' \
  -d @<(sed -n "s/^wrk.body = '\(.*\)'$/\1/p" bench/post_small_fit.lua) | sed 's/.*"id":"\([^"]*\)".*/\1/')
sleep 0.5
wrk -t1 -c32 -d"$duration" --latency "http://127.0.0.1:$port/v1/jobs/$id" | grep -E "Requests/sec|99%|50%|Latency "
echo "== 2. POST /v1/jobs (small poly_fit), 32 connections, $duration"
wrk -t1 -c32 -d"$duration" --latency -s bench/post_small_fit.lua "http://127.0.0.1:$port/v1/jobs" |
  grep -E "Requests/sec|99%|50%|Non-2xx"
echo "   stored: $(curl -s "http://127.0.0.1:$port/metrics" | grep -E '^cablessail_jobs\{' | tr '\n' ' ')"
stop_server

echo "== 3. submit-to-succeeded latency (idle server)"
start_server "$work/b.db"
"$tool" latency "$port" 500
stop_server

echo "== 4. 100,000 stored jobs"
"$tool" seed "$work/c.db" 100000
start_server "$work/c.db" --workers 2
echo "   RSS after start: $(rss_mb) MB"
"$tool" list "$port" 200
wrk -t1 -c8 -d5s --latency "http://127.0.0.1:$port/v1/jobs?limit=100" | grep -E "Requests/sec|99%|50%"
echo "   RSS after listing: $(rss_mb) MB"
stop_server
