#!/usr/bin/env bash
# A 10^5-sample motor_run (a 27 MB result) stored inline in SQLite against as an artifact file:
#   the finish (run end → finished_at as the job resource shows it), GET /result time, the
#   server's RSS after 5 GETs, and the database + WAL + artifact sizes on disk.
# Usage: bash bench/large_result.sh [build/cablessail]   (GET time: median of 5)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/cablessail}
dir=$(mktemp -d)
pid=
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
spec='{"kind":"motor_run","spec":{"duration_s":1.0,"output_dt_s":1e-5}}'

run() {  # $1: label, $2: --result-inline-bytes
  rm -rf "$dir"/db*
  "$bin" serve --db "$dir/db" --port 0 --workers 1 --result-inline-bytes "$2" \
    >"$dir/out" 2>"$dir/err" &
  pid=$!
  for _ in $(seq 100); do grep -q listening "$dir/out" 2>/dev/null && break; sleep 0.1; done
  local port url id job
  port=$(sed -n 's/.*http:\/\/[^:]*:\([0-9]*\).*/\1/p' "$dir/out" | head -1)
  url="http://127.0.0.1:$port"
  id=$(curl -s "$url/v1/jobs" -H 'Content-Type: application/json' -d "$spec" |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
  for _ in $(seq 600); do
    job=$(curl -s "$url/v1/jobs/$id")
    case "$job" in *'"state":"succeeded"'*) break ;; *'"state":"failed"'*) echo "$job"; exit 1 ;; esac
    sleep 0.1
  done
  local gets
  gets=$(for _ in 1 2 3 4 5; do
    curl -s -o "$dir/result" -w '%{time_total}\n' "$url/v1/jobs/$id/result"
  done | median)
  local bytes rss files
  bytes=$(stat -c %s "$dir/result")
  rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status")
  files=$(du -sk "$dir"/db* | awk '{s += $1} END {print s}')
  # The finish, as the store saw it: the worker's wall time is in the result, the job's
  # started→finished span in the resource; their difference is dump + store of the result.
  python3 - "$1" "$job" "$dir/result" "$gets" "$rss" "$files" "$bytes" <<'PY'
import json, sys, datetime
label, job, result_path, gets, rss, files, size = sys.argv[1:]
job = json.loads(job)
t = lambda s: datetime.datetime.fromisoformat(s.replace("Z", "+00:00"))
span = (t(job["finished_at"]) - t(job["started_at"])).total_seconds()
wall = json.load(open(result_path))["wall_time_s"]
print(f"{label:9s} result {int(size)/1e6:.1f} MB  run {wall:.2f} s  start→finish {span:.2f} s "
      f"(finish ~{span - wall:.2f} s)  GET {float(gets)*1000:.0f} ms  RSS {int(rss)/1024:.0f} MB  "
      f"on disk {int(files)/1024:.0f} MB")
PY
  kill "$pid"
  wait "$pid" 2>/dev/null || true
}

run inline 1000000000
run artifact 1048576
