#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the tests and for trying `flowcalib slurm`
# (docs/CLUSTER.md): munged, slurmctld and slurmd on localhost, their config, state, spool,
# sockets and logs under DIR. Needs root (slurmd runs jobs as their users) and Debian's
# slurm-wlm and munge.
#   scripts/slurm_local_cluster.sh start DIR   # prints `export SLURM_CONF=...` on success
#   scripts/slurm_local_cluster.sh stop DIR    # stops the daemons that start began, by PID
# start exits 3 when the cluster cannot start here (not root, packages missing, a daemon
# that will not come up), with the reason on stderr.
set -euo pipefail
command=${1:?usage: slurm_local_cluster.sh start|stop DIR}
dir=$(realpath -m "${2:?usage: slurm_local_cluster.sh start|stop DIR}")
cannot() { echo "slurm_local_cluster: $*" >&2; exit 3; }

stop() {
  for daemon in slurmd slurmctld munged; do
    local pid_file=$dir/$daemon.pid
    [[ -s $pid_file ]] || continue
    local pid
    pid=$(cat "$pid_file")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$pid_file"
  done
}

write_config() {
  local host cpus memory
  host=$(hostname -s)
  cpus=$(nproc)
  memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
  cat > "$dir/slurm.conf" <<EOF
ClusterName=flowcalib-local
SlurmctldHost=$host
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
  [[ $(id -u) == 0 ]] || cannot "needs root (slurmd runs jobs as their users)"
  for tool in munged slurmctld slurmd sbatch sinfo; do
    command -v "$tool" > /dev/null || cannot "$tool not found: apt-get install slurm-wlm munge"
  done
  stop
  mkdir -p "$dir/state" "$dir/spool"
  chmod 700 "$dir"
  [[ -s $dir/munge.key ]] || { dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none; chmod 400 "$dir/munge.key"; }
  munged --force --socket="$dir/munge.socket" --key-file="$dir/munge.key" --pid-file="$dir/munged.pid" \
    --log-file="$dir/munged.log" --seed-file="$dir/munged.seed" || cannot "munged did not start: $(tail -1 "$dir/munged.log" 2>/dev/null)"
  write_config
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -i || { stop; cannot "slurmctld did not start: $(tail -1 "$dir/slurmctld.log" 2>/dev/null)"; }
  slurmd || { stop; cannot "slurmd did not start: $(tail -1 "$dir/slurmd.log" 2>/dev/null)"; }
  for _ in $(seq 150); do
    if sinfo -h -o %t 2>/dev/null | grep -qx 'idle'; then
      echo "export SLURM_CONF=$SLURM_CONF"
      return 0
    fi
    sleep 0.2
  done
  local state
  state=$(sinfo -h -o '%t %E' 2>&1 | head -1)
  stop
  cannot "the node did not become idle in 30 s (sinfo: $state; logs in $dir)"
}

case $command in
  start) start ;;
  stop) stop ;;
  *) echo "usage: slurm_local_cluster.sh start|stop DIR" >&2; exit 2 ;;
esac
