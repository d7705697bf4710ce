#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for tests: `start DIR` writes DIR/slurm.conf, starts
# slurmctld and slurmd in the foreground of their own processes (state, spool and logs in DIR)
# and waits until the node takes jobs; `stop DIR` ends both by their process ids. Every Slurm
# command that should talk to it needs SLURM_CONF=DIR/slurm.conf. Needs root (the daemons run
# jobs as the submitting user) and Debian's slurmctld, slurmd and slurm-client.
set -euo pipefail

cmd=${1:?usage: slurm-cluster.sh start|stop DIR}
dir=$(realpath -m "${2:?usage: slurm-cluster.sh start|stop DIR}")
ctld_port=${RANGEMAP_SLURMCTLD_PORT:-16817}
slurmd_port=${RANGEMAP_SLURMD_PORT:-16818}

stop() {
  for daemon in slurmd slurmctld; do
    if [[ -f "$dir/$daemon.pid.own" ]]; then
      pid=$(cat "$dir/$daemon.pid.own")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
      rm -f "$dir/$daemon.pid.own"
    fi
  done
}

case "$cmd" in
  start)
    host=$(hostname -s)
    cpus=$(nproc)
    # Below the machine's memory: slurmd refuses a node that claims more than it has.
    memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 3 / 4 ))
    mkdir -p "$dir/state" "$dir/spool"
    cat > "$dir/slurm.conf" <<CONF
ClusterName=rangemap-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
AuthType=auth/none
CredType=cred/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
# The main scheduler every second (default: a minute): dependent jobs start as soon as they may.
SchedulerParameters=sched_interval=1
MpiDefault=none
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF="$dir/slurm.conf"
    slurmctld -D -i -f "$SLURM_CONF" > "$dir/slurmctld.out" 2>&1 &
    echo $! > "$dir/slurmctld.pid.own"
    slurmd -D -f "$SLURM_CONF" > "$dir/slurmd.out" 2>&1 &
    echo $! > "$dir/slurmd.pid.own"
    for _ in $(seq 300); do
      if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
        echo "slurm-cluster: one node up (SLURM_CONF=$SLURM_CONF)"
        exit 0
      fi
      sleep 0.1
    done
    echo "slurm-cluster: the node did not come up in 30 s; logs in $dir" >&2
    tail -n 20 "$dir"/slurmctld.log "$dir"/slurmd.log "$dir"/*.out >&2 || true
    stop
    exit 1
    ;;
  stop) stop ;;
  *) echo "usage: slurm-cluster.sh start|stop DIR" >&2; exit 2 ;;
esac
