#!/usr/bin/env bash
# A one-node Slurm cluster in a scratch folder, without systemd, for the slurm tests:
#   tests/slurm/cluster.sh start DIR   munged, slurmctld and slurmd with DIR/slurm.conf
#                                      (NodeName=localhost, CPUs from nproc); prints the
#                                      SLURM_CONF line to export
#   tests/slurm/cluster.sh stop DIR    cancels every job, scontrol shutdown, then munged;
#                                      waits until no daemon and no job step of the cluster
#                                      is left (kill -9 after 20 s)
# Root only (slurmd runs jobs as their users). Its own ports and munge socket, so a system
# Slurm or munge on the machine is left alone.
set -euo pipefail

cmd=${1:?usage: cluster.sh start|stop DIR}
dir=$(realpath -m "${2:?usage: cluster.sh start|stop DIR}")
port=${BTF_SLURM_PORT:-16817}

pids() { cat "$dir"/munged.pid "$dir"/slurmctld.pid "$dir"/slurmd.pid 2>/dev/null || true; }
alive() { for p in $(pids); do kill -0 "$p" 2>/dev/null && return 0; done; return 1; }

# Job steps of this cluster (slurmstepd outlives slurmd): found by the SLURM_CONF they carry.
steps() {
  for p in $(pgrep -x slurmstepd 2>/dev/null); do
    { tr '\0' '\n' < "/proc/$p/environ"; } 2>/dev/null | grep -qx "SLURM_CONF=$dir/slurm.conf" && echo "$p"
  done
  true
}

stop() {
  if [ -f "$dir/slurm.conf" ]; then
    export SLURM_CONF="$dir/slurm.conf"
    # Jobs first: shutting the daemons down leaves running steps behind.
    scancel --quiet --full --user=root >/dev/null 2>&1 || true
    for _ in $(seq 1 40); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.5; done
    scontrol shutdown >/dev/null 2>&1 || true
  fi
  for _ in $(seq 1 40); do
    local left=0
    for p in $(cat "$dir"/slurmctld.pid "$dir"/slurmd.pid 2>/dev/null); do
      kill -0 "$p" 2>/dev/null && left=1
    done
    [ $left -eq 0 ] && break
    sleep 0.5
  done
  # Whatever did not stop on request.
  for p in $(cat "$dir"/slurmctld.pid "$dir"/slurmd.pid 2>/dev/null); do
    kill -9 "$p" 2>/dev/null || true
  done
  if [ -f "$dir/munged.pid" ]; then
    kill "$(cat "$dir/munged.pid")" 2>/dev/null || true
  fi
  for _ in $(seq 1 20); do alive || break; sleep 0.5; done
  for p in $(pids) $(steps); do kill -9 "$p" 2>/dev/null || true; done
  sleep 0.2
  if alive || [ -n "$(steps)" ]; then
    echo "cluster.sh: still running: $(pids) $(steps)" >&2
    exit 1
  fi
  rm -f "$dir"/*.pid
}

start() {
  [ "$(id -u)" -eq 0 ] || { echo "cluster.sh: needs root (slurmd runs jobs as their users)" >&2; exit 1; }
  for tool in munged mungekey slurmctld slurmd sbatch; do
    command -v "$tool" >/dev/null || { echo "cluster.sh: $tool missing (scripts/setup.sh installs slurm-wlm and munge)" >&2; exit 1; }
  done
  mkdir -p "$dir"/state "$dir"/spool "$dir"/munge
  chmod 700 "$dir"/munge
  [ -f "$dir/munge/munge.key" ] || mungekey -c -k "$dir/munge/munge.key" >/dev/null 2>&1 ||
    { dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none; }
  chmod 600 "$dir/munge/munge.key"
  munged --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/seed"
  local cpus memory
  cpus=$(nproc)
  # Slurm refuses a node whose RealMemory exceeds what it finds: a little under MemTotal.
  memory=$(awk '/MemTotal/ { print int($2 / 1024 * 0.9) }' /proc/meminfo)
  cat > "$dir/slurm.conf" <<CONF
ClusterName=btftest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
KillWait=5
MailProg=/bin/true
DependencyParameters=kill_invalid_depend
MinJobAge=300
NodeName=localhost CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -c -f "$dir/slurm.conf"
  slurmd -f "$dir/slurm.conf"
  for _ in $(seq 1 60); do
    if sinfo -h -o '%t' 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
      echo "SLURM_CONF=$dir/slurm.conf"
      return 0
    fi
    sleep 0.5
  done
  echo "cluster.sh: the node did not come up; see $dir/slurmctld.log and $dir/slurmd.log" >&2
  stop
  exit 1
}

case "$cmd" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: cluster.sh start|stop DIR" >&2; exit 2 ;;
esac
