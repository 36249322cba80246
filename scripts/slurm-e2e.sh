#!/bin/bash
# End-to-end test of the SLURM recipe (deploy/slurm) on a one-node cluster on localhost:
# installs Debian's slurm-wlm and munge if missing, starts munged, slurmctld and slurmd
# with a private configuration, submits a 4-task array of `generate --shard` plus the
# dependent merge through deploy/slurm/submit.sh, waits (bounded), compares the merged file
# with an unsharded run, and stops the daemons it started (by their pids).
#
#   scripts/slurm-e2e.sh [GAITMAP_BINARY]      (as root; default: target/release/gaitmap)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
gaitmap=$(realpath "${1:-$root/target/release/gaitmap}")
[ -x "$gaitmap" ] || { echo "slurm-e2e: no gaitmap binary at $gaitmap (cargo build --release)" >&2; exit 1; }
shards=4
limit=${SLURM_E2E_TIMEOUT:-300}

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/gaitmap-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  local rc=$?
  # Jobs first (their steps outlive slurmd otherwise), then the daemons.
  if [ -n "${SLURM_CONF:-}" ] && [ ${#pids[@]} -gt 1 ]; then
    scancel --quiet --full -u root 2>/dev/null || true
    for _ in $(seq 50); do [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ $rc -ne 0 ]; then
    for log in "$work"/*.log "$work"/parts/*.log; do
      [ -f "$log" ] && { echo "--- $log"; tail -n 20 "$log"; }
    done
  fi
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT

# munge: a key of our own and a daemon with its own socket, so a system munged is left alone.
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 700 "$work/munge"; chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/seed"
for _ in $(seq 50); do [ -s "$work/munge/munged.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/munge/munged.pid")")

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work/state" "$work/spool"
export SLURM_CONF="$work/slurm.conf"
cat >"$SLURM_CONF" <<CONF
ClusterName=gaitmap-e2e
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=$((16817 + RANDOM % 1000))
SlurmdPort=$((17817 + RANDOM % 1000))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=e2e Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i >>"$work/slurmctld.log" 2>&1 &
pids+=($!)
slurmd -D >>"$work/slurmd.log" 2>&1 &
pids+=($!)
for i in $(seq 100); do
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  [ "$i" = 100 ] && { echo "slurm-e2e: the node did not come up (state '$state')" >&2; exit 1; }
  sleep 0.3
done

# The job: the bundled part, dry and with adhesion kept small so CI stays fast.
flags=(--shape "$root/data/part.csv" --samples 240 --fingers 3 --mu 0.3 --adhesion 1.5 --radius 7 --backend cpu)
"$gaitmap" generate "${flags[@]}" -o "$work/whole.gmap" 2>"$work/whole.log"
GAITMAP="$gaitmap" "$root/deploy/slurm/submit.sh" "$shards" "$work/parts" "$work/merged.gmap" -- "${flags[@]}" \
  | tee "$work/submit.log"
start=$(date +%s)
while queued=$(squeue -h -o %i) && [ -n "$queued" ]; do
  if [ $(($(date +%s) - start)) -gt "$limit" ]; then
    echo "slurm-e2e: jobs still queued after $limit s:" >&2; squeue >&2; exit 1
  fi
  sleep 1
done
squeue -h -o %i >/dev/null || { echo "slurm-e2e: squeue failed" >&2; exit 1; }
[ -f "$work/merged.gmap" ] || { echo "slurm-e2e: the merge job wrote no file" >&2; exit 1; }
parts=$(ls "$work/parts"/part-*.gmap | wc -l)
[ "$parts" = "$shards" ] || { echo "slurm-e2e: $parts parts, expected $shards" >&2; exit 1; }
cmp "$work/whole.gmap" "$work/merged.gmap"
echo "slurm-e2e: $shards array tasks and the merge ran through sbatch; the merged file equals the unsharded one ($(stat -c %s "$work/merged.gmap") bytes, $(($(date +%s) - start)) s)"
