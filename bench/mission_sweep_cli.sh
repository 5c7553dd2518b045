#!/usr/bin/env bash
# Issue 25's measurement as a user runs it: Solar Cruiser attitude at 60 boom lengths (20 ... 49.5
# m), `cablessail run sweep.json --threads 1`, with trapezoid roll (the default) and without roll.
# Prints, per run, wall / user / sys seconds, the CPU (user + sys) and wall ms per check, the max
# RSS and the minor page faults (GNU time). The same sweep in-process: build/bench_mission
# --benchmark_filter=SweepBoomLength60.
# Usage: bash bench/mission_sweep_cli.sh [BINARY (build/cablessail)] [RUNS (3)]
set -euo pipefail
binary=${1:-build/cablessail}
runs=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for roll in trapezoid none; do
  cat >"$work/sweep-$roll.json" <<EOF
{"kind": "mission_check", "name": "SC attitude, 60 boom lengths",
 "base": {"spacecraft": {"preset": "solar_cruiser", "boom": {}}, "control": "attitude",
          "boom_length": "given", "roll_method": "$roll"},
 "axes": [{"path": "/spacecraft/boom/length_m", "range": {"from": 20, "to": 49.5, "points": 60}}],
 "collect": {"outcome": "/outcome", "tension_n": "/required_tension_n", "stroke_m": "/cable_displacement_m",
             "twist_deg": "/required_twist_deg", "deflection_m": "/boom_displacement_m"}}
EOF
done
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
for roll in trapezoid none; do
  for ((i = 1; i <= runs; ++i)); do
    /usr/bin/time -o "$work/time" -f "%e %U %S %M %R" \
      "$binary" run "$work/sweep-$roll.json" --threads 1 >"$work/table.json"
    read -r wall user sys rss faults <"$work/time"
    points=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["rows"]))' \
      "$work/table.json")
    python3 - "$roll" "$wall" "$user" "$sys" "$rss" "$faults" "$points" <<'EOF'
import sys
roll, wall, user, sys_s, rss, faults, points = sys.argv[1:]
wall, user, sys_s, points = float(wall), float(user), float(sys_s), int(points)
print(f"roll {roll:9s} wall {wall:.2f} s user {user:.2f} s sys {sys_s:.2f} s: "
      f"{1e3 * (user + sys_s) / points:.2f} ms CPU, {1e3 * wall / points:.2f} ms wall per check "
      f"({points} checks), max RSS {int(rss) / 1024:.1f} MB, {faults} minor faults")
EOF
  done
done
