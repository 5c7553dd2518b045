#!/usr/bin/env bash
# 110 POSTs of 1,000-point poly_fit sweeps against a fresh accept-only server; prints the status counts.
# Usage: bash bench/sweep_limits.sh [build/cablessail] [token]   (with "token": --auth required and a writer token)
set -euo pipefail
bin=${1:-build/cablessail}; mode=${2:-}
dir=$(mktemp -d)
port=$((20000 + RANDOM % 30000))
args=(serve --db "$dir/s.db" --port "$port" --workers 0)
hdr=()
if [ "$mode" = token ]; then
  tok=$("$bin" token create --db "$dir/s.db" --user ann --project p1 --role writer 2>/dev/null | head -1)
  args+=(--auth required); hdr=(-H "Authorization: Bearer $tok")
fi
"$bin" "${args[@]}" >"$dir/out" 2>"$dir/err" &
pid=$!
trap 'kill $pid 2>/dev/null || true; wait $pid 2>/dev/null; rm -rf "$dir"' EXIT
for _ in $(seq 100); do grep -q listening "$dir/out" 2>/dev/null && break; sleep 0.1; done
for i in $(seq 1 110); do
  printf '{"kind":"poly_fit","reuse":"never","base":{"x":[0,1,2,3,4],"y":{"a":[1,3,5,7,9]},"orders":[1]},"axes":[{"path":"/y/a/4","range":{"from":%d,"to":%d,"points":1000}}]}' "$i" "$((i+1))" >"$dir/b.json"
  curl -s -o "$dir/r.json" -D "$dir/h.txt" -w '%{http_code}\n' "http://127.0.0.1:$port/v1/sweeps" "${hdr[@]}" -H 'Content-Type: application/json' -d @"$dir/b.json" >>"$dir/codes"
done
sort "$dir/codes" | uniq -c
echo "last answer: $(grep -i retry-after "$dir/h.txt" | tr -d '\r') $(cat "$dir/r.json" | head -c 300)"
echo "queued children: $(sqlite3 -cmd '.timeout 5000' "$dir/s.db" "SELECT COUNT(*) FROM jobs WHERE state='queued'")"
