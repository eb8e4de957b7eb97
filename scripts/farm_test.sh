#!/usr/bin/env bash
# Runs the farm examples for real: examples/batch/slurm.sh as an array job on a
# one-node Slurm cluster started here (munged, slurmctld, slurmd on 127.0.0.1, every
# file in one temporary folder), and examples/batch/parallel.sh 4 under GNU parallel.
# Each run's outputs must be byte-identical to a one-process `shade batch` of the same
# list, its per-task logs must hold each job exactly once, a broken job must fail only
# its own task, and a resubmission after `scancel` of one array index must render only
# that task's jobs. The daemons are stopped by their process ids, also on failure.
# Usage: bash scripts/farm_test.sh   (after scripts/setup.sh and scripts/build.sh shade)
#        FARM_KEEP=1 keeps the temporary folder for a look afterwards.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
started=$SECONDS

skip() {
  echo "farm_test: skipped: $*"
  exit 0
}
fail() {
  echo "farm_test: FAILED: $*" >&2
  exit 1
}

[[ -x $repo/build/bin/shade ]] || fail "no build/bin/shade: run scripts/build.sh shade first"
need() {
  for tool in "$@"; do
    command -v "$tool" > /dev/null || fail "$tool is missing: run scripts/setup.sh (slurm-wlm, munge, parallel)"
  done
}
need parallel

tmp=$(mktemp -d /tmp/shade-farm.XXXXXX)
daemon_pids=()
cleanup() {
  local rc=$?
  # A check that failed mid-array leaves tasks running: cancel them while slurmctld is up,
  # so no task outlives the daemons.
  if [[ -n ${SLURM_CONF:-} ]] && ((${#daemon_pids[@]} > 1)); then
    scancel --quiet --user "$(id -un)" 2> /dev/null || true
    for _ in $(seq 50); do [[ -z $(squeue -h -o %i 2> /dev/null) ]] && break; sleep 0.1; done
  fi
  for pid in "${daemon_pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  for pid in "${daemon_pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null || true
  done
  if [[ $rc -ne 0 ]]; then
    for log in "$tmp"/munge/munged.log "$tmp"/slurm/slurmctld.log "$tmp"/slurm/slurmd.log; do
      [[ -f $log ]] && { echo "--- last lines of $log" >&2; tail -15 "$log" >&2; }
    done
  fi
  if [[ ${FARM_KEEP:-} == 1 ]]; then echo "farm_test: kept $tmp"; else rm -rf "$tmp"; fi
}
trap cleanup EXIT
trap "exit 143" TERM INT
# GNU parallel keeps state under $HOME/.parallel: keep it in the temporary folder.
export HOME=$tmp/home PARALLEL_HOME=$tmp/home/.parallel
mkdir -p "$HOME"

# A copy of what the examples read (their paths are relative to the repository root),
# with the build linked in: every output and log lands inside $tmp.
workspace() {
  local dir=$tmp/$1
  mkdir -p "$dir/build"
  cp -r "$repo/examples" "$repo/configs" "$dir/"
  ln -s "$repo/build/bin" "$dir/build/bin"
  echo "$dir"
}
# A broken job (a scene that is not there) appended to the list's jobs; prints the
# shard that holds it, as `shade batch --list` numbers the jobs.
add_broken_job() {
  cat >> "$1/examples/batch/jobs.yaml" << 'EOF'
  - {name: broken, scene: ../models/NoSuchModel/glTF/NoSuchModel.gltf, config: ../../configs/three-point.yaml}
EOF
  local index
  index=$(cd "$1" && build/bin/shade batch examples/batch/jobs.yaml --list | awk -F'\t' '$2 == "broken" { print $1 }')
  [[ -n $index ]] || fail "the broken job is not in the list"
  echo $((index % shards))
}

# check_run DIR LOGS... [OPTIONS]: scripts/farm_check.py against the reference.
check_run() {
  local dir=$1
  shift
  "$repo/scripts/farm_check.py" "$dir" "$ref" "$tmp/ref.jsonl" "$@"
}
# step TITLE: prints the time the previous step took, then the next step's title.
step() {
  [[ -z ${step_title:-} ]] || echo "  ($((SECONDS - step_started)) s)"
  step_title=$1
  step_started=$SECONDS
  [[ -z $1 ]] || echo "farm_test: $1"
}
shards=4

step "the reference: shade batch examples/batch/jobs.yaml, one process"
ref=$(workspace ref)
(cd "$ref" && build/bin/shade batch examples/batch/jobs.yaml --quiet --log "$tmp/ref.jsonl") ||
  fail "the one-process batch failed"
check_run "$ref" "$tmp/ref.jsonl" > /dev/null || fail "the one-process batch did not render every job"

# ---------------------------------------------------------------- GNU parallel
step "bash examples/batch/parallel.sh $shards"
dir=$(workspace parallel)
(cd "$dir" && bash examples/batch/parallel.sh $shards --joblog "$tmp/parallel.joblog") ||
  fail "parallel.sh exited $?"
check_run "$dir" "$dir"/out/batch/log-*.jsonl || fail "parallel.sh's outputs or logs"

step "the same with a broken job in the list"
dir=$(workspace parallel-broken)
broken=$(add_broken_job "$dir")
rc=0
(cd "$dir" && bash examples/batch/parallel.sh $shards --joblog "$tmp/parallel-broken.joblog") || rc=$?
[[ $rc -ne 0 ]] || fail "parallel.sh should fail when a job fails"
# The joblog's Exitval column (7th) by shard: the command's last word is the shard's log.
exits=$(awk 'NR > 1 { print $NF ":" $7 }' "$tmp/parallel-broken.joblog" | sed -E 's/.*log-([0-9]+)\.jsonl/\1/' | sort -n)
echo "  shards (index:exit code): $(echo $exits)"
[[ $(echo "$exits" | grep -c "^$broken:1$") -eq 1 && $(echo "$exits" | grep -c ':0$') -eq $((shards - 1)) ]] ||
  fail "only shard $broken should fail: $exits"
check_run "$dir" "$dir"/out/batch/log-*.jsonl --failed broken || fail "parallel.sh's outputs with a broken job"
# Slurm's daemons run as root here (SlurmUser=root): a user without root cannot start them.
if [[ $(id -u) -ne 0 ]]; then
  step ""
  skip "Slurm: its daemons need root (this is uid $(id -u)); GNU parallel passed"
fi
need munged slurmctld slurmd sbatch scontrol scancel squeue sinfo

# ---------------------------------------------------------------- Slurm, one node
free_port() {
  local port=$1
  while (exec 3<> "/dev/tcp/127.0.0.1/$port") 2> /dev/null; do port=$((port + 1)); done
  echo "$port"
}
start_slurm() {
  mkdir -p "$tmp/munge" "$tmp/slurm/state" "$tmp/slurm/spool"
  chmod 700 "$tmp/munge"
  head -c 1024 /dev/urandom > "$tmp/munge/munge.key"
  chmod 600 "$tmp/munge/munge.key"
  munged --foreground --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/munge.socket" \
    --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munge/munged.log" \
    --seed-file="$tmp/munge/munged.seed" > "$tmp/munge/munged.out" 2>&1 &
  daemon_pids+=($!)
  for _ in $(seq 50); do [[ -S $tmp/munge/munge.socket ]] && break; sleep 0.1; done
  [[ -S $tmp/munge/munge.socket ]] || skip "munged did not start (see $tmp/munge/munged.log)"

  local ctld_port slurmd_port cpus host
  ctld_port=$(free_port 16817)
  slurmd_port=$(free_port $((ctld_port + 1)))
  cpus=$(nproc)
  host=$(hostname -s)
  export SLURM_CONF=$tmp/slurm/slurm.conf
  cat > "$SLURM_CONF" << EOF
# Generated by scripts/farm_test.sh: one node, this machine's $cpus cores, localhost only.
ClusterName=shadefarm
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
StateSaveLocation=$tmp/slurm/state
SlurmdSpoolDir=$tmp/slurm/spool
SlurmctldPidFile=$tmp/slurm/slurmctld.pid
SlurmdPidFile=$tmp/slurm/slurmd.pid
SlurmctldLogFile=$tmp/slurm/slurmctld.log
SlurmdLogFile=$tmp/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$tmp/slurm/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=sched_min_interval=100000
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
NodeName=farm0 NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=farm Nodes=farm0 Default=YES MaxTime=INFINITE State=UP
EOF
  slurmctld -D -i -f "$SLURM_CONF" > "$tmp/slurm/slurmctld.out" 2>&1 &
  daemon_pids+=($!)
  slurmd -D -N farm0 -f "$SLURM_CONF" > "$tmp/slurm/slurmd.out" 2>&1 &
  daemon_pids+=($!)
  local state=""
  for _ in $(seq 150); do
    state=$(sinfo -h -N -o %T 2> /dev/null || true)
    [[ $state == idle ]] && break
    sleep 0.2
  done
  [[ $state == idle ]] || skip "the Slurm daemons did not start (node state '${state:-none}'; see $tmp/slurm/*.log)"
}

# wait_job ID: until no task of the array is pending, running or completing (two minutes at most).
wait_job() {
  for _ in $(seq 1200); do
    [[ -z $(squeue -h -j "$1" -t PD,R,CG -o %i 2> /dev/null) ]] && return 0
    sleep 0.1
  done
  fail "Slurm job $1 did not finish in two minutes"
}
# task_exit_codes ID: "index:exit code:state" for each array task, from slurmctld's records.
task_exit_codes() {
  scontrol -o show job "$1" | sed -E 's/.*ArrayTaskId=([0-9]+).*JobState=([A-Z]+).*ExitCode=([0-9]+):.*/\1:\3:\2/' | sort -n
}
submit() {
  local id
  id=$(sbatch --parsable "$@" examples/batch/slurm.sh) || fail "sbatch $* failed"
  echo "${id%%;*}"
}

step "a one-node Slurm cluster: munged, slurmctld, slurmd"
start_slurm
echo "  Slurm $(sinfo -V | cut -d' ' -f2), one node with $(nproc) CPUs"
array=0-$((shards - 1))

step "sbatch --array=$array examples/batch/slurm.sh"
dir=$(workspace slurm)
# Slurm opens a task's --output file before the script runs: its folder must exist.
mkdir -p "$dir/out/batch"
job=$(cd "$dir" && submit --array=$array)
wait_job "$job"
codes=$(task_exit_codes "$job")
[[ $(echo $codes) == "0:0:COMPLETED 1:0:COMPLETED 2:0:COMPLETED 3:0:COMPLETED" ]] || fail "not every task completed: $codes"
check_run "$dir" "$dir"/out/batch/log-*.jsonl --progress "$dir"/out/batch/slurm-"$job"_*.log ||
  fail "the Slurm array's outputs or logs"

step "the same with a broken job in the list"
dir=$(workspace slurm-broken)
broken=$(add_broken_job "$dir")
mkdir -p "$dir/out/batch"
job=$(cd "$dir" && submit --array=$array)
wait_job "$job"
codes=$(task_exit_codes "$job")
echo "  tasks (index:exit code:state): $(echo $codes)"
[[ $(echo "$codes" | grep -c ':0:COMPLETED$') -eq $((shards - 1)) ]] || fail "the other tasks should complete: $codes"
echo "$codes" | grep -q "^$broken:1:FAILED$" || fail "task $broken (the broken job's shard) should fail with exit 1: $codes"
# slurmctld's job completion record (what sacct reads where accounting is set up).
grep -qE "JobState=FAILED .*ArrayJobId=$job ArrayTaskId=$broken .*ExitCode=1:0" "$tmp/slurm/jobcomp.txt" ||
  fail "the job completion record does not show task $broken failed"
[[ $(grep -c "JobState=FAILED" "$tmp/slurm/jobcomp.txt") -eq 1 ]] || fail "more than one task failed"
grep -q "NoSuchModel.gltf: no such file" "$dir/out/batch/slurm-${job}_$broken.log" ||
  fail "task $broken's log does not name the broken job"
check_run "$dir" "$dir"/out/batch/log-*.jsonl --progress "$dir"/out/batch/slurm-"$job"_*.log --failed broken ||
  fail "the broken array's outputs or logs"

cancelled=2
step "scancel of task $cancelled, then the array again (--resume)"
dir=$(workspace slurm-resume)
mkdir -p "$dir/out/batch"
# Held, so the cancelled task is still pending whatever the machine's speed.
job=$(cd "$dir" && submit --hold --array=$array)
scancel "${job}_$cancelled"
# A pending task that is cancelled leaves the array (without a database Slurm keeps no
# record of it): the array lists the other indices.
remaining=$(scontrol -o show job "$job" | sed -E 's/.*ArrayTaskId=([^ ]+).*/\1/')
[[ $remaining == "0-1,3" ]] || fail "after scancel ${job}_$cancelled the array holds tasks $remaining"
scontrol release "$job"
wait_job "$job"
codes=$(task_exit_codes "$job")
[[ $(echo $codes) == "0:0:COMPLETED 1:0:COMPLETED 3:0:COMPLETED" ]] || fail "tasks 0, 1 and 3 should complete: $codes"
[[ ! -e $dir/out/batch/log-$cancelled.jsonl ]] || fail "the cancelled task ran"
job=$(cd "$dir" && submit --array=$array)
wait_job "$job"
check_run "$dir" "$dir"/out/batch/log-*.jsonl --rendered "$cancelled/$shards" || fail "the resubmission"

step ""

echo "farm_test: passed in $((SECONDS - started)) s"
