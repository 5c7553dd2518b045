#!/usr/bin/env bash
# Sweep figures over HTTP against a real server (accept-only, so nothing runs while we measure):
#   POST of a 10,000-point mission_check grid → 202 (validation + one transaction)   ≤ 2 s
#   GET /table of its 10,000 rows as JSON and as CSV (children marked finished)     ≤ 200 ms
#   POST /cancel of the 10,000 queued children                                       ≤ 1 s
#   server RSS with 100,000 children stored                                          ≤ 200 MB
# Usage: bash bench/sweep_http.sh [build/cablessail]   (each figure: median of 5)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/cablessail}
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
"$bin" serve --db "$dir/s.db" --port 0 --workers 0 >"$dir/out" 2>"$dir/err" &
pid=$!
for _ in $(seq 100); do grep -q listening "$dir/out" 2>/dev/null && break; sleep 0.1; done
port=$(sed -n 's/.*http:\/\/[^:]*:\([0-9]*\).*/\1/p' "$dir/out" | head -1)
url="http://127.0.0.1:$port"

python3 - "$dir" <<'EOF'
import json, sys
d = sys.argv[1]
margins = [1 + 0.02 * i for i in range(100)]
tensions = [100.0 + i for i in range(100)]
grid = {"kind": "mission_check", "reuse": "never",
        "base": {"spacecraft": "solar_cruiser", "roll_method": "none"},
        "axes": [{"path": "/margin", "values": margins}, {"path": "/max_tension_n", "values": tensions}],
        "collect": {"outcome": "/outcome", "tension_n": "/required_tension_n",
                    "stroke_m": "/cable_displacement_m", "deflection_m": "/boom_displacement_m",
                    "binding": "/binding/pitch_yaw"}}
json.dump(grid, open(d + "/grid.json", "w"))
big = {"kind": "poly_fit", "reuse": "never",
       "base": {"x": [0, 1, 2, 3, 4], "y": {"a": [1, 3, 5, 7, 9]}, "orders": [1]},
       "axes": [{"path": "/y/a/4", "range": {"from": 0, "to": 1, "points": 1000}},
                {"path": "/y/a/0", "range": {"from": 0, "to": 1, "points": 100}}]}
json.dump(big, open(d + "/big.json", "w"))
EOF

median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
post() { curl -s -o "$dir/resp" -w '%{time_total}\n' "$url$1" -H 'Content-Type: application/json' -d @"$2"; }

submit=(); table_json=(); table_csv=(); cancel=()
for rep in 1 2 3 4 5; do
  submit+=("$(post /v1/sweeps "$dir/grid.json")")
  id=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["id"])' "$dir/resp")
  sqlite3 "$dir/s.db" "UPDATE jobs SET state='succeeded', collected=json_array('pass', 86.43859500397262, 0.01283936251494211, 8.303080730161442, 'sia35_clock90') WHERE sweep_id='$id'" 2>/dev/null ||
    sqlite3 -cmd '.timeout 5000' "$dir/s.db" "UPDATE jobs SET state='succeeded' WHERE sweep_id='$id'"
  table_json+=("$(curl -s -o /dev/null -w '%{time_total}\n' "$url/v1/sweeps/$id/table")")
  table_csv+=("$(curl -s -o /dev/null -w '%{time_total}\n' "$url/v1/sweeps/$id/table.csv")")
  sqlite3 -cmd '.timeout 5000' "$dir/s.db" "UPDATE jobs SET state='queued', collected=NULL WHERE sweep_id='$id'"
  cancel+=("$(curl -s -o /dev/null -w '%{time_total}\n' -X POST "$url/v1/sweeps/$id/cancel" -H 'Content-Type: application/json' -d '{}')")
done
rows=$(curl -s "$url/v1/sweeps/$id/table" | python3 -c 'import json,sys; print(len(json.load(sys.stdin)["rows"]))')
printf 'submit 10,000-point mission_check grid: median %s s (5 runs: %s)\n' "$(printf '%s\n' "${submit[@]}" | median)" "${submit[*]}"
printf 'table of %s rows, JSON: median %s s; CSV: median %s s\n' "$rows" \
  "$(printf '%s\n' "${table_json[@]}" | median)" "$(printf '%s\n' "${table_csv[@]}" | median)"
printf 'cancel 10,000 queued children: median %s s\n' "$(printf '%s\n' "${cancel[@]}" | median)"

t=$(post /v1/sweeps "$dir/big.json")
kids=$(sqlite3 -cmd '.timeout 5000' "$dir/s.db" "SELECT COUNT(*) FROM jobs WHERE sweep_id IS NOT NULL")
rss=$(awk '/VmRSS/ {print $2}' /proc/$pid/status)
curl -s "$url/v1/sweeps?limit=10" >/dev/null
rss_after=$(awk '/VmRSS/ {print $2}' /proc/$pid/status)
printf 'submit 100,000-point poly_fit sweep: %s s; children stored: %s; server RSS %d MB (after a listing: %d MB)\n' \
  "$t" "$kids" $((rss / 1024)) $((rss_after / 1024))
