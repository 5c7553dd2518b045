#!/usr/bin/env bash
# deploy/slurm/up.sh — bring up a two-node Slurm on this one machine (Debian 12, slurm-wlm 22.05),
# for the Slurm executor's tests and benchmarks. No systemd, no cgroups, no slurmdbd: munged,
# slurmctld and two slurmd "nodes" (n1, n2: Debian's multiple-slurmd build, a port each) run as
# plain processes; everything but munge's key and socket lives under one directory.
# Idempotent: daemons that are really running are left alone; it returns once both nodes answer.
#   env CABLESSAIL_SLURM_BASE  state/log/conf directory (/tmp/cablessail-slurm)
#       CABLESSAIL_SLURM_CPUS  CPUs each node advertises (4; more than the cores oversubscribes,
#                              so more array tasks start per scheduler tick)
#       CABLESSAIL_SLURM_PORT  slurmctld port (6817); the nodes use PORT+1 and PORT+2
# Prints `export SLURM_CONF=...` on stdout (eval "$(deploy/slurm/up.sh)").
set -euo pipefail
BASE=${CABLESSAIL_SLURM_BASE:-/tmp/cablessail-slurm}
CPUS=${CABLESSAIL_SLURM_CPUS:-4}
PORT=${CABLESSAIL_SLURM_PORT:-6817}
NODES=(n1 n2)
export SLURM_CONF=$BASE/slurm.conf
HERE=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=common.sh
. "$HERE/common.sh"

install_missing() {
  local missing=() p
  for p in slurm-wlm munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  log "installing ${missing[*]} from Debian"
  # The image's policy-rc.d keeps postinst from starting the daemons; this script starts them.
  apt-get -o DPkg::Lock::Timeout=300 update -qq
  DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=300 install -y -qq \
    --no-install-recommends "${missing[@]}" >/dev/null
}

write_conf() {
  mkdir -p "$BASE"/{state,log,run,spool}
  chmod 0755 "$BASE"  # slurmctld runs as user slurm and must reach its files
  chown slurm:slurm "$BASE"/state "$BASE"/log "$BASE"/run
  local tmp=$SLURM_CONF.tmp n i=0
  cat >"$tmp" <<CONF
ClusterName=cablessail
SlurmctldHost=localhost
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=$PORT
StateSaveLocation=$BASE/state
SlurmdSpoolDir=$BASE/spool/%n
SlurmctldPidFile=$BASE/run/slurmctld.pid
SlurmdPidFile=$BASE/run/slurmd-%n.pid
SlurmctldLogFile=$BASE/log/slurmctld.log
SlurmdLogFile=$BASE/log/slurmd-%n.log
SlurmdParameters=config_overrides
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$BASE/log/jobcomp.txt
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MaxArraySize=10001
SlurmctldTimeout=30
SlurmdTimeout=10
InactiveLimit=0
KillWait=2
MinJobAge=300
Waittime=0
CONF
  for n in "${NODES[@]}"; do
    i=$((i + 1))
    echo "NodeName=$n NodeHostname=localhost NodeAddr=127.0.0.1 Port=$((PORT + i)) CPUs=$CPUS Sockets=1 CoresPerSocket=$CPUS ThreadsPerCore=1 RealMemory=2000 State=UNKNOWN" >>"$tmp"
  done
  echo "PartitionName=debug Nodes=$(IFS=,; echo "${NODES[*]}") Default=YES MaxTime=INFINITE State=UP" >>"$tmp"
  mv "$tmp" "$SLURM_CONF"
}

start_munge() {
  munge_ok && return 0  # a health check, not the pid file (which may be stale after kill -9)
  [ -s /etc/munge/munge.key ] || /usr/sbin/mungekey --create --keyfile=/etc/munge/munge.key
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
  install -d -o munge -g munge -m 0755 /run/munge
  rm -f /run/munge/munged.pid
  runuser -u munge -- /usr/sbin/munged
  local i
  for ((i = 0; i < 50; i++)); do munge_ok && return 0; sleep 0.1; done
  log "munged did not come up"
  return 1
}

wait_ready() { # both nodes schedulable (idle, or busy with jobs recovered from a previous run)
  local i states
  for ((i = 0; i < 300; i++)); do
    states=$(timeout 5 sinfo -h -N -o '%N %T' 2>/dev/null | sort -u || true)
    if [ "$(echo "$states" | grep -cE ' (idle|mixed|allocated|completing)$')" -ge ${#NODES[@]} ]; then
      return 0
    fi
    sleep 0.1
  done
  log "nodes not ready after 30 s: $states"
  tail -n 20 "$BASE"/log/slurmctld.log "$BASE"/log/slurmd-*.log >&2 || true
  return 1
}

install_missing
write_conf
start_munge
alive "$(pid_of "$BASE/run/slurmctld.pid")" || /usr/sbin/slurmctld -f "$SLURM_CONF"
for n in "${NODES[@]}"; do
  alive "$(pid_of "$BASE/run/slurmd-$n.pid")" || /usr/sbin/slurmd -f "$SLURM_CONF" -N "$n"
done
wait_ready
log "up: $(sinfo -h -N -o '%N:%T' | tr '\n' ' ')"
echo "export SLURM_CONF=$SLURM_CONF"
