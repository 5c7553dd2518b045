#!/usr/bin/env bash
# deploy/slurm/down.sh — stop what up.sh started (only the PIDs it recorded) and remove its state,
# so the next up.sh starts clean. Every job is cancelled first, so no job process outlives slurmd.
# Idempotent: nothing running is fine. Env as for up.sh; --keep-state keeps $BASE.
set -uo pipefail
BASE=${CABLESSAIL_SLURM_BASE:-/tmp/cablessail-slurm}
export SLURM_CONF=$BASE/slurm.conf
HERE=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=common.sh
. "$HERE/common.sh"

wait_gone() { # wait_gone SECONDS PID...: SIGKILL whatever is still alive after SECONDS
  local t=$1 i p n
  shift
  for ((i = 0; i < t * 20; i++)); do
    n=0
    for p in "$@"; do alive "$p" && n=1; done
    [ $n = 0 ] && return 0
    sleep 0.05
  done
  for p in "$@"; do alive "$p" && { log "SIGKILL $p"; kill -9 "$p" 2>/dev/null; }; done
  return 0
}

pids=()
ctld=$(pid_of "$BASE/run/slurmctld.pid")
if [ -f "$SLURM_CONF" ] && alive "$ctld" && munge_ok; then
  ids=$(timeout 10 squeue -h -o %A 2>/dev/null | sort -u)
  # shellcheck disable=SC2086
  [ -n "$ids" ] && timeout 10 scancel $ids 2>/dev/null
  for ((i = 0; i < 100; i++)); do
    [ -z "$(timeout 5 squeue -h -t PD,R,CG 2>/dev/null)" ] && break
    sleep 0.1
  done
fi
for f in "$BASE"/run/slurmctld.pid "$BASE"/run/slurmd-*.pid; do
  p=$(pid_of "$f")
  alive "$p" && { kill "$p" 2>/dev/null; pids+=("$p"); }
done
[ ${#pids[@]} -gt 0 ] && wait_gone 10 "${pids[@]}"
p=$(pid_of /run/munge/munged.pid)
alive "$p" && { kill "$p" 2>/dev/null; wait_gone 5 "$p"; }
rm -f "$BASE"/run/*.pid
[ "${1:-}" = --keep-state ] || rm -rf "$BASE"
log "down"
exit 0
