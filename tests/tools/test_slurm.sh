#!/bin/bash
# lans-sweep --backend slurm on a real one-node Slurm cluster on localhost.
#
#   tests/tools/test_slurm.sh LANS_TRAIN [SOURCE_DIR]
#
# Starts munged, slurmctld and slurmd (Debian's slurm-wlm and munge; nothing is installed here) from a
# configuration written to a temporary directory, submits a two-cell sweep of tiny point-mass runs as
# one array job, requeues one array task while it trains, waits (bounded), and checks that both run
# directories are complete and identical to the same cells run by the local backend: metrics.csv in
# every column but wall_time_s, and config.txt. Fails (never skips) when a daemon does not start,
# printing its log. The daemons it started are stopped by their pids on exit.
set -euo pipefail

LANS_TRAIN=$(realpath "${1:?usage: test_slurm.sh LANS_TRAIN [SOURCE_DIR]}")
SRC=$(realpath "${2:-$(dirname "$0")/../..}")
SWEEP="/usr/bin/python3 $SRC/scripts/lans-sweep"
T=$(mktemp -d /tmp/lans-slurm-test.XXXXXX)
chmod 0755 "$T"
PIDS=()
T0=$(date +%s.%N)
elapsed() { printf '%.1f' "$(echo "$(date +%s.%N) - $T0" | bc)"; }
say() { echo "[test_slurm $(elapsed)s] $*"; }

show_logs() {
  local f
  for f in "$T"/munged.log "$T"/slurmctld.log "$T"/slurmd.log "$T"/*.out "$T"/slurm-root/.lans-sweep/slurm/*.out; do
    [ -e "$f" ] || continue
    echo "----- $f"
    tail -n 60 "$f"
  done
}
cleanup() {
  local status=$? p
  if [ "$status" -ne 0 ]; then echo "test_slurm: FAILED (status $status); logs:"; show_logs; fi
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  rm -rf "$T"
  exit "$status"
}
trap cleanup EXIT
die() { echo "test_slurm: $*" >&2; exit 1; }
wait_for() {  # seconds description command...
  local limit=$1 what=$2
  shift 2
  local end=$(( $(date +%s) + limit ))
  until "$@" >/dev/null 2>&1; do
    [ "$(date +%s)" -lt "$end" ] || die "timed out after ${limit}s waiting for $what"
    local p
    for p in "${PIDS[@]}"; do kill -0 "$p" 2>/dev/null || die "a daemon (pid $p) exited while waiting for $what"; done
    sleep 0.2
  done
}

for tool in munged mungekey slurmctld slurmd sbatch scontrol squeue bc; do
  command -v "$tool" >/dev/null || die "$tool is not installed (scripts/install-deps.sh installs slurm-wlm and munge)"
done

# --- munge: a root-owned 0600 key and every path in the temporary directory
mungekey --create --keyfile="$T/munge.key" --force
chmod 0600 "$T/munge.key"
munged --foreground --force --key-file="$T/munge.key" --socket="$T/munge.socket" \
  --log-file="$T/munged.log" --pid-file="$T/munged.pid" --seed-file="$T/munged.seed" >"$T/munged.out" 2>&1 &
PIDS+=($!)
wait_for 10 "munged's socket" test -S "$T/munge.socket"
say "munged up"

# --- slurm.conf for one node named after this host, on two free localhost ports
NODE=$(hostname -s)
read -r CPUS MEM < <(slurmd -C | awk '{for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] } print v["CPUs"], v["RealMemory"]}')
MEM=$(( MEM < 1000 ? MEM : 1000 ))
read -r PORT1 PORT2 < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
mkdir -p "$T/state" "$T/spool"
cat >"$T/slurm.conf" <<EOF
ClusterName=lanstest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$PORT1
SlurmdPort=$PORT2
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$T/munge.socket,cred_expire=10
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
KillWait=5
MinJobAge=600
MailProg=/bin/true
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=test Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$T/slurm.conf
slurmctld -D -c -f "$SLURM_CONF" >"$T/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >"$T/slurmd.out" 2>&1 &
PIDS+=($!)
idle() { sinfo -h -N -o '%t' 2>/dev/null | grep -qx idle; }
wait_for 20 "the node to be idle (slurmctld and slurmd)" idle
say "slurmctld and slurmd up, node $NODE idle"

# --- the sweep: two tiny point-mass cells; the second is long enough to be requeued mid-run
cat >"$T/sweep.toml" <<EOF
name = "slurmtest"
root = "$T/unused-root"
methods = ["lans", "gru_sac"]
seeds = [3]
[budget]
rollouts = 12
grad_steps = 5
[set]
eval_every = 5
eval_episodes = 2
[tasks."point-mass"]
[slurm]
time = "00:05:00"
cpus_per_task = 1
max_parallel = 2
grace = 0
EOF

$SWEEP run "$T/sweep.toml" --backend slurm --dry-run --lans-train "$LANS_TRAIN" --root "$T/slurm-root" \
  >"$T/dry.sbatch"
grep -q -- '--array=0-1%2' "$T/dry.sbatch" || die "the dry run's script has no --array=0-1%2"
JOB=$($SWEEP run "$T/sweep.toml" --backend slurm --lans-train "$LANS_TRAIN" --root "$T/slurm-root" 2>"$T/submit.out")
[[ "$JOB" =~ ^[0-9]+$ ]] || { cat "$T/submit.out"; die "submission printed no job id: '$JOB'"; }
say "submitted array job $JOB"

# Requeue array task 1 once its cell has a checkpoint (it then resumes from it).
CKPT="$T/slurm-root/point-mass/gru_sac/seed-3/checkpoint/state.bin"
requeued=0
end=$(( $(date +%s) + 60 ))
while [ "$(date +%s)" -lt "$end" ]; do
  state=$(scontrol -o show job "${JOB}_1" 2>/dev/null | grep -o 'JobState=[A-Z]*' | cut -d= -f2 || true)
  if [ "$state" = RUNNING ] && [ -e "$CKPT" ]; then
    scontrol requeue "${JOB}_1" && requeued=1
    say "requeued ${JOB}_1 while it was running (checkpoint present)"
    break
  fi
  [ "$state" = COMPLETED ] && break
  sleep 0.05
done
[ "$requeued" = 1 ] || say "note: ${JOB}_1 finished before it could be requeued"

states() { scontrol -o show job "$JOB" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 | sort | uniq -c; }
finished() { ! squeue -h -j "$JOB" 2>/dev/null | grep -q .; }
wait_for 120 "array job $JOB to finish (states: $(states | tr '\n' ' '))" finished
say "array job finished: $(states | tr '\n' ' ')"
bad=$(scontrol -o show job "$JOB" | grep -o 'JobState=[A-Z_]*' | grep -vc 'JobState=COMPLETED' || true)
[ "$bad" = 0 ] || die "array tasks not COMPLETED: $(states | tr '\n' ' ')"
if [ "$requeued" = 1 ]; then
  scontrol -o show job "${JOB}_1" | grep -q 'Restarts=[1-9]' || die "task ${JOB}_1 shows no restart after the requeue"
  grep -q resuming "$T/slurm-root/point-mass/gru_sac/seed-3/lans-train.stderr.log" ||
    die "the requeued cell's log shows no resumption"
fi

# --- the same cells by the local backend, then compare
$SWEEP run "$T/sweep.toml" --lans-train "$LANS_TRAIN" --root "$T/local-root" 2>"$T/local.out" ||
  { cat "$T/local.out"; die "the local backend failed"; }
say "local backend done"
for cell in point-mass/lans/seed-3 point-mass/gru_sac/seed-3; do
  a=$T/slurm-root/$cell b=$T/local-root/$cell
  for f in config.txt metrics.csv checkpoint/state.bin lans-train.stdout.log; do
    [ -s "$a/$f" ] || die "slurm cell $cell has no $f"
  done
  cmp -s "$a/config.txt" "$b/config.txt" || die "$cell: config.txt differs between slurm and local"
  cut -d, -f1-9 "$a/metrics.csv" >"$T/a.csv"
  cut -d, -f1-9 "$b/metrics.csv" >"$T/b.csv"
  cmp -s "$T/a.csv" "$T/b.csv" || { diff "$T/a.csv" "$T/b.csv" || true; die "$cell: metrics.csv differs"; }
  rows=$(( $(wc -l <"$T/a.csv") - 1 ))
  [ "$rows" = 13 ] || die "$cell: $rows evaluation rows, expected 13 (untrained + 12 rollouts)"
  say "$cell: slurm and local identical ($rows evaluation rows, config.txt)"
done
$SWEEP status "$T/sweep.toml" --root "$T/slurm-root" | tee "$T/status.out"
grep -q '2 done' "$T/status.out" || die "status does not show both slurm cells done"
out=$($SWEEP run "$T/sweep.toml" --backend slurm --lans-train "$LANS_TRAIN" --root "$T/slurm-root" 2>&1)
echo "$out" | grep -q "nothing to submit" || die "a finished sweep was submitted again: $out"
say "PASSED"
