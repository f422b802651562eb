#!/usr/bin/env bash
# Starts a private single-node Slurm cluster (munged, slurmctld, slurmd) for Loom's tests.
#   tests/slurm/start_local_slurm.sh DIR
# Everything lives in DIR: slurm.conf, the munge key and socket, state, spool, logs and pid files.
# The daemons listen on ports chosen from this process's id (not Slurm's defaults) and run as the
# current user (root in a container: SlurmUser=root). Waits until `sinfo` shows the node idle.
# Prints `export SLURM_CONF=DIR/slurm.conf` on success and writes it to DIR/env.sh too (sourcing
# this script exports it). Exit 1 with the failing step and its log on any failure; the daemons
# it started stay for tests/slurm/stop_local_slurm.sh DIR to stop.
set -u
dir="${1:?usage: start_local_slurm.sh DIR}"
mkdir -p "$dir" || exit 1
dir="$(cd "$dir" && pwd)"
fail() { echo "start_local_slurm: $*" >&2; exit 1; }
for p in slurmctld slurmd sinfo sbatch; do
  command -v "$p" >/dev/null 2>&1 || fail "$p not found (Debian packages slurm-wlm, slurm-client)"
done
mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/munge"
node="$(hostname -s)"
cpus="$(nproc)"
mem_mib=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 8 / 10 ))
# Two free ports (not in /proc/net/tcp*), starting from one derived from this process's id.
port_used() {
  local hex
  hex="$(printf ':%04X ' "$1")"
  cat /proc/net/tcp /proc/net/tcp6 2>/dev/null | awk '{print $2" "}' | grep -q -- "$hex"
}
base=$(( 20000 + ($$ % 20000) ))
for _ in $(seq 1 50); do
  port_used "$base" || port_used $((base + 1)) || break
  base=$(( base + 2 ))
done
user="$(id -un)"

auth="auth/munge"
cred="cred/munge"
authinfo="AuthInfo=socket=$dir/munge/munge.socket"
if command -v munged >/dev/null 2>&1; then
  key="$dir/munge/munge.key"
  if command -v mungekey >/dev/null 2>&1; then
    mungekey --create --keyfile="$key" --force >"$dir/log/mungekey.log" 2>&1 || fail "mungekey failed: $(cat "$dir/log/mungekey.log")"
  else
    dd if=/dev/urandom of="$key" bs=1 count=1024 status=none || fail "cannot write a munge key"
  fi
  chmod 600 "$key"
  munged --force --socket="$dir/munge/munge.socket" --key-file="$key" --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" >"$dir/log/munged.out" 2>&1 ||
    fail "munged did not start: $(cat "$dir/log/munged.out" "$dir/log/munged.log" 2>/dev/null)"
else
  auth="auth/none"; cred="cred/none"; authinfo=""
fi

cat >"$dir/slurm.conf" <<CONF
ClusterName=loomtest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$base
SlurmdPort=$((base + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=$auth
CredType=$cred
$authinfo
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mib State=UNKNOWN
PartitionName=loom Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"
echo "export SLURM_CONF=$SLURM_CONF" >"$dir/env.sh"

slurmctld -c -f "$SLURM_CONF" >"$dir/log/slurmctld.out" 2>&1 ||
  fail "slurmctld did not start: $(cat "$dir/log/slurmctld.out"; tail -20 "$dir/log/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" -N "$node" >"$dir/log/slurmd.out" 2>&1 ||
  fail "slurmd did not start: $(cat "$dir/log/slurmd.out"; tail -20 "$dir/log/slurmd.log" 2>/dev/null)"

state=""
for _ in $(seq 1 60); do
  state="$(sinfo -h -N -n "$node" -o %t 2>&1)"
  case "$state" in idle*) echo "export SLURM_CONF=$SLURM_CONF"; exit 0 ;; esac
  case "$state" in drain*|down*|inval*) scontrol update nodename="$node" state=resume >/dev/null 2>&1 ;; esac
  sleep 1
done
fail "node $node not idle after 60 s (sinfo: $state)
slurmctld.log: $(tail -20 "$dir/log/slurmctld.log" 2>/dev/null)
slurmd.log: $(tail -20 "$dir/log/slurmd.log" 2>/dev/null)"
