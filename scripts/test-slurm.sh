#!/usr/bin/env bash
# A one-node Slurm on this machine for the sweep test: munged and slurmctld + slurmd with a
# configuration of their own in a temporary folder (nothing under /etc touched, nothing left
# running), a 2x2 droplet sweep submitted with sbatch (--emit slurm), waited for, collected, and
# its sweep.csv compared with the same sweep run by droplet itself. Needs root (slurmd) and
# Debian's slurm-wlm and munge; without them it says so and exits 0 (skipped).
# Usage: scripts/test-slurm.sh [BUILD_DIR]   (default build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
droplet=$(realpath "$build/cli/droplet")
for tool in munged slurmctld slurmd sbatch; do
  command -v "$tool" >/dev/null || { echo "test-slurm: skipped: no $tool (apt-get install slurm-wlm munge)"; exit 0; }
done
[ "$(id -u)" -eq 0 ] || { echo "test-slurm: skipped: slurmd needs root"; exit 0; }

work=$(mktemp -d /tmp/droplet-slurm.XXXXXX)
chmod 755 "$work"
pids=()
stop() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  done
}
trap stop EXIT

# munge: a key of its own, owned by munge, and a socket in $work.
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=128 count=1 status=none
chown -R munge:munge "$work/munge"
chmod 700 "$work/munge"
chmod 400 "$work/munge/munge.key"
mkdir -p "$work/munge-run"  # the socket's folder: everyone may reach it
chown munge:munge "$work/munge-run"
chmod 755 "$work/munge-run"
socket="$work/munge-run/munge.socket"
runuser -u munge -- munged --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge-run/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munged.seed"
for _ in $(seq 50); do [ -s "$work/munge-run/munged.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/munge-run/munged.pid")")

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=droplet-test
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do [ -s "$work/slurmctld.pid" ] && [ -s "$work/slurmd.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmd.pid")" "$(cat "$work/slurmctld.pid")")
ready=0
for _ in $(seq 100); do
  if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then ready=1; break; fi
  sleep 0.2
done
[ $ready -eq 1 ] || { echo "test-slurm: the node did not come up"; tail -20 "$work/slurmctld.log" "$work/slurmd.log"; exit 1; }

short=(--set time.end=0.03 --set time.output_interval=0.01 --set threads=1)
vary=(--vary air.temperature=30,40 --vary model.drag_kr=0,7e-7)
"$droplet" sweep -o "$work/local" "${vary[@]}" "${short[@]}" --jobs 2 >/dev/null
"$droplet" sweep -o "$work/slurm" "${vary[@]}" "${short[@]}" --emit slurm
sbatch --wait "$work/slurm/sweep.sbatch"
"$droplet" sweep --collect "$work/slurm"
if cmp "$work/local/sweep.csv" "$work/slurm/sweep.csv"; then
  echo "test-slurm: the 2x2 sweep through Slurm gives the same sweep.csv as run by droplet"
  status=0
else
  echo "test-slurm: the sweep.csv through Slurm differs:"; diff "$work/local/sweep.csv" "$work/slurm/sweep.csv" || true
  status=1
fi
stop
trap - EXIT
[ $status -eq 0 ] && rm -rf "$work"
exit $status
