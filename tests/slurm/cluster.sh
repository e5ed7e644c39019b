#!/usr/bin/env bash
# A one-node SLURM cluster from Debian's packages, for tests/test_slurm.py (and by hand):
#
#   tests/slurm/cluster.sh start DIR [--accounting]   # munged, slurmctld, slurmd (and mariadb + slurmdbd)
#   tests/slurm/cluster.sh stop DIR                     # every daemon it started, by the pid files in DIR
#
# Needs root and `apt-get install slurm-wlm munge` (and `slurmdbd mariadb-server` for --accounting), on a machine
# with no SLURM of its own: the clients find the cluster by /etc/slurm/slurm.conf, a link to DIR/slurm.conf that
# stop removes (Snakemake's job steps drop SLURM_CONF from their environment, so it cannot point elsewhere).
# Everything else the cluster writes (state, spool, logs, pids, the database) stays in DIR. Without --accounting
# there is no slurmdbd, as on many small sites: sacct then answers nothing.
set -euo pipefail

usage() { echo "usage: $0 start|stop DIR [--accounting]" >&2; exit 2; }
[ $# -ge 2 ] || usage
action=$1
dir=$(mkdir -p "$2" && cd "$2" && pwd)
accounting=${3:-}
host=$(hostname -s)

wait_for() { # seconds, description, command...
  local seconds=$1 what=$2; shift 2
  local deadline=$((SECONDS + seconds))
  while [ $SECONDS -lt $deadline ]; do timeout 5 "$@" > /dev/null 2>&1 && return 0; sleep 0.25; done
  echo "cluster.sh: $what did not come up in ${seconds} s; logs in $dir/log" >&2
  tail -n 20 "$dir"/log/* >&2 || true
  return 1
}

stop() {
  for conf in slurm slurmdbd; do
    if [ -L "/etc/slurm/$conf.conf" ] && [ "$(readlink "/etc/slurm/$conf.conf")" = "$dir/$conf.conf" ]; then
      rm "/etc/slurm/$conf.conf"
    fi
  done
  for name in slurmd slurmctld slurmdbd mariadb munged; do
    [ -f "$dir/pid/$name.pid" ] || continue
    pid=$(cat "$dir/pid/$name.pid")
    kill "$pid" 2> /dev/null || true
    for _ in $(seq 40); do kill -0 "$pid" 2> /dev/null || break; sleep 0.25; done
    kill -9 "$pid" 2> /dev/null || true
    rm -f "$dir/pid/$name.pid"
  done
}

start() {
  [ "$(id -u)" = 0 ] || { echo "cluster.sh: needs root (the daemons run as root here)" >&2; exit 2; }
  for cmd in munged slurmctld slurmd sbatch; do
    command -v "$cmd" > /dev/null || { echo "cluster.sh: $cmd not found: apt-get install slurm-wlm munge" >&2; exit 2; }
  done
  if [ -e /etc/slurm/slurm.conf ] && [ "$(readlink /etc/slurm/slurm.conf)" != "$dir/slurm.conf" ]; then
    echo "cluster.sh: /etc/slurm/slurm.conf exists: this machine has a SLURM of its own; not touching it" >&2
    exit 2
  fi
  mkdir -p "$dir"/{log,pid,state,spool,mysql} /etc/slurm
  chmod 755 "$dir"
  local mem cpus
  cpus=$(nproc)
  mem=$(awk '/MemAvailable/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
  local acct_lines="AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none"
  if [ "$accounting" = "--accounting" ]; then
    acct_lines="AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=$host
AccountingStoragePort=${RINGSIM_SLURMDBD_PORT:-16819}
JobAcctGatherType=jobacct_gather/linux"
  fi
  cat > "$dir/slurm.conf" <<CONF
ClusterName=ringsim-test
SlurmctldHost=$host
SlurmctldPort=${RINGSIM_SLURMCTLD_PORT:-16817}
SlurmdPort=${RINGSIM_SLURMD_PORT:-16818}
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/pid/slurmctld.pid
SlurmdPidFile=$dir/pid/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SchedulerType=sched/backfill
MinJobAge=300
$acct_lines
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
PartitionName=other Nodes=$host Default=NO MaxTime=INFINITE State=UP
CONF
  ln -sfn "$dir/slurm.conf" /etc/slurm/slurm.conf

  # munged at its default socket, which every SLURM client and daemon asks
  mkdir -p /run/munge && chown munge: /run/munge
  if [ ! -S /run/munge/munge.socket.2 ] || ! munge -n > /dev/null 2>&1; then
    runuser -u munge -- munged --force
    wait_for 10 munged munge -n
    cp /run/munge/munged.pid "$dir/pid/munged.pid"
  fi

  if [ "$accounting" = "--accounting" ]; then
    command -v slurmdbd > /dev/null && command -v mariadbd > /dev/null \
      || { echo "cluster.sh: --accounting needs apt-get install slurmdbd mariadb-server" >&2; exit 2; }
    local db=$dir/mysql port=${RINGSIM_MARIADB_PORT:-16306}
    chown mysql: "$db"
    [ -d "$db/data/mysql" ] || mariadb-install-db --user=mysql --datadir="$db/data" > "$dir/log/mariadb-install.log" 2>&1
    mariadbd --user=mysql --datadir="$db/data" --socket="$db/mysql.sock" --bind-address=127.0.0.1 --port="$port" \
      --pid-file="$db/mariadb.pid" --log-error="$db/mariadb.log" > /dev/null 2>&1 &
    wait_for 30 mariadb mariadb --socket="$db/mysql.sock" -e "select 1"
    cp "$db/mariadb.pid" "$dir/pid/mariadb.pid"
    mariadb --socket="$db/mysql.sock" -e "create database if not exists slurm_acct_db;
      create user if not exists 'slurm'@'127.0.0.1' identified by 'ringsim-test';
      grant all on slurm_acct_db.* to 'slurm'@'127.0.0.1'"
    cat > "$dir/slurmdbd.conf" <<CONF
AuthType=auth/munge
DbdHost=$host
DbdPort=${RINGSIM_SLURMDBD_PORT:-16819}
SlurmUser=root
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$port
StorageLoc=slurm_acct_db
StorageUser=slurm
StoragePass=ringsim-test
PidFile=$dir/pid/slurmdbd.pid
LogFile=$dir/log/slurmdbd.log
CONF
    chmod 600 "$dir/slurmdbd.conf"
    ln -sfn "$dir/slurmdbd.conf" /etc/slurm/slurmdbd.conf
    slurmdbd
    wait_for 30 slurmdbd sacctmgr -i show cluster
    sacctmgr -i add cluster ringsim-test > /dev/null 2>&1 || true
  fi

  slurmctld
  wait_for 30 slurmctld scontrol ping
  slurmd
  wait_for 30 slurmd bash -c "sinfo -h -N -o %T | grep -q idle"
  echo "cluster.sh: one-node cluster up ($host, $cpus CPUs, ${mem} MB${accounting:+, with slurmdbd})"
}

case $action in
  start) start ;;
  stop) stop ;;
  *) usage ;;
esac
