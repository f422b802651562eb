#!/usr/bin/env bash
# Stops the cluster tests/slurm/start_local_slurm.sh DIR started: cancels its jobs, then ends
# slurmd, slurmctld and munged by the process ids in DIR's pid files. Safe to run twice.
set -u
dir="${1:?usage: stop_local_slurm.sh DIR}"
[ -f "$dir/slurm.conf" ] && export SLURM_CONF="$dir/slurm.conf"
if [ -n "${SLURM_CONF:-}" ] && [ -f "$dir/slurmctld.pid" ]; then
  scancel --full --user="$(id -un)" >/dev/null 2>&1
  for _ in $(seq 1 20); do
    [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
    sleep 0.5
  done
fi
for f in slurmd.pid slurmctld.pid munge/munged.pid; do
  [ -f "$dir/$f" ] || continue
  pid="$(cat "$dir/$f")"
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 1 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
  fi
  rm -f "$dir/$f"
done
exit 0
