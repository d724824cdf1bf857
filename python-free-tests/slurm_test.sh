#!/usr/bin/env bash
# samples/batch/slurm.sbatch on a real one-node Slurm cluster (docs/scale-out.md#a-local-slurm-cluster):
# munged, slurmctld and slurmd started in a temporary folder with their ports on 127.0.0.1,
# texgraph installed with `cmake --install` into a prefix on PATH, then
#   1. the sample job array submitted with `sbatch --wait` (overriding only --cpus-per-task
#      and --mem to fit this node): its files must equal one `texgraph batch` process's,
#      bit for bit;
#   2. a heavier copy of the manifest submitted, array task 0 cancelled with `scancel`
#      (SIGTERM) while it bakes its second job: no temporary file may be left, every file
#      there must be complete (equal to the one-process bake's), and `sbatch --wait
#      --array=0` must complete the set, keeping (--skip-existing) the job the task finished.
# Everything is stopped and removed at the end, also on failure or a timeout.
# Usage: slurm_test.sh BUILD_DIR SOURCE_DIR
# Exit 77 (ctest: skipped) when this cannot run Slurm: not root (slurmd runs jobs as their
# users), or slurm-wlm/munge not installed unless TEXGRAPH_REQUIRE_SLURM=1 (.ci/run sets it
# after installing them; then it is a failure).
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)

skip() { echo "slurm_test: SKIPPED: $*"; exit 77; }
fail() { echo "slurm_test: FAILED: $*" >&2; exit 1; }
log() { echo "slurm_test: $*"; }

[ "$(id -u)" -eq 0 ] || skip "needs root (slurmd starts each job as its user)"
for tool in munged slurmctld slurmd sbatch squeue scancel scontrol; do
  if ! command -v "$tool" > /dev/null && [ ! -x "/usr/sbin/$tool" ]; then
    [ "${TEXGRAPH_REQUIRE_SLURM:-0}" = 1 ] && fail "$tool is not installed (apt-get install slurm-wlm munge)"
    skip "$tool is not installed (apt-get install slurm-wlm munge; .ci/run does)"
  fi
done
export PATH="$PATH:/usr/sbin"

work=$(mktemp -d /tmp/texgraph-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  local code=$?
  # Jobs first (their tasks would keep writing), then the daemons, then the files.
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ]; then
    scancel --full --quiet -u root 2> /dev/null || true
  fi
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null || true
  done
  if [ "$code" -ne 0 ] && [ "$code" -ne 77 ]; then
    for f in "$work"/slurmctld.log "$work"/slurmd.log "$work"/munged.log; do
      [ -f "$f" ] && { echo "--- $f (last lines)"; tail -n 30 "$f"; }
    done
    for f in "$work"/*/logs/*.out; do [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }; done
  fi
  rm -rf "$work"
  exit "$code"
}
trap cleanup EXIT
trap 'exit 124' INT TERM

# A free TCP port on 127.0.0.1 (several copies of this test may run at once).
free_port() {
  local p
  while :; do
    p=$((20000 + RANDOM % 20000))
    if ! (exec 3<> "/dev/tcp/127.0.0.1/$p") 2> /dev/null; then echo "$p"; return; fi
  done
}

# --- texgraph, installed as a user would -----------------------------------------------------
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
export PATH="$work/prefix/bin:$PATH"
[ "$(command -v texgraph)" = "$work/prefix/bin/texgraph" ] || fail "the installed texgraph is not first on PATH"

# --- munge ----------------------------------------------------------------------------------
mkdir -m 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munge_socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$munge_socket" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" \
  --log-file="$work/munged.log" || fail "munged did not start"
pids+=("$(cat "$work/munge/munged.pid")")

# --- slurmctld and slurmd ---------------------------------------------------------------------
cpus=$(nproc)
mem_mb=2048
node=texgraph-test
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
mkdir -p "$work/state" "$work/spool"
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" << EOF
ClusterName=texgraph-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$munge_socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool/%n
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1,bf_interval=1,sched_min_interval=100000
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
KillWait=10
MinJobAge=300
SlurmdParameters=config_overrides
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$(hostname) CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -i -f "$SLURM_CONF" || fail "slurmctld did not start"
for _ in $(seq 50); do [ -s "$work/slurmctld.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmctld.pid")")
slurmd -N "$node" -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 50); do [ -s "$work/slurmd.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmd.pid")")
for _ in $(seq 60); do
  state=$(sinfo -h -n "$node" -o %t 2> /dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || fail "the node did not become idle (state '$state')"
log "cluster up: slurmctld on 127.0.0.1:$ctld_port, slurmd $node on :$slurmd_port, $cpus CPUs, $mem_mb MB"

# Only --cpus-per-task and --mem change, to fit this node.
overrides=(--cpus-per-task=1 --mem=400M)

# A folder with the repository's samples, where the batch writes (samples/batch/out/...).
tree() {
  mkdir -p "$work/$1/logs"
  cp -r "$src/samples" "$work/$1/"
  rm -rf "$work/$1/samples/batch/out"
}
# Every output file of a tree: the path and its checksum, sorted.
sums() { (cd "$work/$1/samples/batch/out" && find . -type f -print0 | sort -z | xargs -0 sha256sum); }

# --- 1. the sample array against one process ------------------------------------------------
tree one
(cd "$work/one" && texgraph batch samples/batch/variants.json --quiet) || fail "texgraph batch (one process)"
tree array
start=$(date +%s.%N)
(cd "$work/array" && timeout 180 sbatch --wait "${overrides[@]}" samples/batch/slurm.sbatch) > "$work/sbatch.log" ||
  { cat "$work/sbatch.log"; fail "sbatch --wait samples/batch/slurm.sbatch"; }
end=$(date +%s.%N)
files=$(sums one | wc -l)
[ "$files" -eq 29 ] || fail "one process wrote $files files, not the 29 of docs/scale-out.md"
diff <(sums one) <(sums array) > "$work/diff.log" || { cat "$work/diff.log"; fail "the array's files differ from one process's"; }
for i in 0 1 2 3 4 5 6 7; do
  [ -f "$work/array/reports/variants.$i.json" ] || fail "no report of task $i"
done
log "1. sbatch --wait of the 8-task array: $files files, the same as one texgraph batch, in $(awk "BEGIN { print $end - $start }") s"

# --- 2. scancel a running task, then resubmit it --------------------------------------------
# The same manifest with larger textures, so that a task runs for seconds.
heavier() {
  sed -e 's/"size": 256,/"size": 1536,/' "$src/samples/batch/variants.json" > "$work/$1/samples/batch/variants.json"
}
tree heavy_one
heavier heavy_one
(cd "$work/heavy_one" && texgraph batch samples/batch/variants.json --quiet) || fail "texgraph batch (heavier, one process)"
tree heavy
heavier heavy
job=$(cd "$work/heavy" && sbatch --parsable "${overrides[@]}" samples/batch/slurm.sbatch)
job=${job%%;*}
# Task 0 bakes jobs 0, 8 (stone) and 16 (the volume): it is cancelled once its report says
# that job 0 is done (the report is rewritten during the run), in the middle of job 8.
task=0
report="$work/heavy/reports/variants.$task.json"
for _ in $(seq 1200); do
  [ -f "$report" ] && break
  sleep 0.05
done
[ -f "$report" ] || fail "task $task of job $job wrote no report while running"
grep -q '"complete": false' "$report" || fail "task $task finished before it could be cancelled"
scancel "${job}_${task}"
log "2. cancelled task $task of job $job (scancel ${job}_${task})"
for _ in $(seq 1200); do
  [ -z "$(squeue -h -j "$job" 2> /dev/null)" ] && break
  sleep 0.1
done
[ -z "$(squeue -h -j "$job")" ] || fail "job $job did not finish"
grep -q '"complete": false' "$report" || fail "task $task's report is complete: it was not stopped"
cancelled_log="$work/heavy/logs/texgraph-${job}_${task}.out"
grep -q "stopped by SIGTERM" "$cancelled_log" || { cat "$cancelled_log"; fail "task $task was not stopped by SIGTERM while baking"; }
leftovers=$(cd "$work/heavy" && find . -name '.*.tmp-*')
[ -z "$leftovers" ] || fail "temporary files left after scancel: $leftovers"
# Whatever is there is whole: each file equals the one-process bake's.
join -j 2 <(sums heavy | sort -k 2) <(sums heavy_one | sort -k 2) | awk '$2 != $3 { print $1; bad = 1 } END { exit bad }' \
  > "$work/partial.log" || { cat "$work/partial.log"; fail "files differ from the one-process bake after scancel"; }
have=$(sums heavy | wc -l)
want=$(sums heavy_one | wc -l)
[ "$have" -lt "$want" ] || fail "the cancelled task had written all its files: nothing to resume"
log "2. after scancel: $have of $want files, all complete, no temporary file"
(cd "$work/heavy" && timeout 180 sbatch --wait "${overrides[@]}" --array="$task" samples/batch/slurm.sbatch) > "$work/resubmit.log" ||
  { cat "$work/resubmit.log"; fail "resubmitting task $task"; }
diff <(sums heavy_one) <(sums heavy) > "$work/diff2.log" || { cat "$work/diff2.log"; fail "the resubmitted set differs from one process's"; }
grep -q '"complete": true' "$report" || fail "task $task's report is not complete"
kept=$(grep -c '"resume": "skipped"' "$report" || true)
[ "$kept" -ge 1 ] || fail "the resubmitted task kept none of the jobs its report showed done"
log "2. sbatch --wait --array=$task completed the set ($kept jobs of the task kept by --skip-existing): $want files, the same as one texgraph batch"
log "passed"
