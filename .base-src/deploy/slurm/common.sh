# Shared by up.sh and down.sh (sourced).
log() { echo "[slurm] $*" >&2; }
pid_of() { [ -s "$1" ] && cat "$1" || true; }
# alive PID: running, not a zombie (kill -0 is true for one), and one of our daemons (a stale pid
# file may name a reused PID).
alive() {
  local st
  [ -n "${1:-}" ] || return 1
  st=$(ps -o stat=,comm= -p "$1" 2>/dev/null) || return 1
  case $st in Z*) return 1 ;; esac
  case $st in *slurmctld* | *slurmd* | *munged*) return 0 ;; esac
  return 1
}
munge_ok() { timeout 5 munge -n </dev/null 2>/dev/null | timeout 5 unmunge >/dev/null 2>&1; }
