#!/usr/bin/env bash
# A sweep on a real Slurm cluster: one node on 127.0.0.1 (munged, slurmctld, slurmd, Debian's
# slurm-wlm), set up in a temporary folder, the README's job-array script
# (scripts/slurm-array.sh) submitted as it is with `sbatch --array`, one array task requeued
# while it runs, then `sweep merge` of the shards compared byte for byte with an unsharded run.
#
#   scripts/slurm-local-test.sh            # as root; installs slurm-wlm and munge if missing
#
# MULTIAXLE_BIN=PATH uses that binary instead of building one (the default is the test-profile
# build that `cargo test` leaves in the target folder). Every wait is bounded; every daemon is
# started here, in the foreground, and stopped here by its PID, on failure too.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)

say() { printf 'slurm-local-test [%3d s]: %s\n' "$SECONDS" "$*" >&2; }
fail() {
  say "FAILED: $*"
  exit 1
}

[[ $(id -u) == 0 ]] || fail "run as root: slurmd starts the job steps as the submitting user"

# --- Packages -------------------------------------------------------------------------------
install_packages() {
  local missing=0 c
  for c in munged munge unmunge slurmctld slurmd sbatch squeue scontrol scancel; do
    command -v "$c" >/dev/null 2>&1 || missing=1
  done
  ((missing)) || return 0
  command -v apt-get >/dev/null 2>&1 ||
    fail "slurm-wlm and munge are not installed and there is no apt-get to install them"
  say "installing slurm-wlm and munge (apt-get)"
  # The packages' own services must not start: this test starts its own daemons. A
  # policy-rc.d that denies every start is what Debian provides for this; put one in place
  # only for the install, unless the machine has one.
  local policy=/usr/sbin/policy-rc.d made_policy=0
  if [[ ! -e $policy ]]; then
    printf '#!/bin/sh\nexit 101\n' >"$policy"
    chmod 755 "$policy"
    made_policy=1
    trap 'rm -f /usr/sbin/policy-rc.d' EXIT
    trap 'exit 130' INT TERM
  fi
  local ok=1 install=(timeout 600 apt-get install -y -q --no-install-recommends slurm-wlm munge)
  export DEBIAN_FRONTEND=noninteractive
  # The package lists are fetched only if the install fails without them (a fresh machine):
  # .ci/run may just have fetched them for Chromium.
  if ! "${install[@]}" >/dev/null 2>&1; then
    timeout 600 apt-get update -q >/dev/null || ok=0
    ((ok)) && { "${install[@]}" >/dev/null || ok=0; }
  fi
  if ((made_policy)); then
    rm -f "$policy"
    trap - EXIT
  fi
  ((ok)) || fail "apt-get could not install slurm-wlm and munge"
}
install_packages

# --- The binary -----------------------------------------------------------------------------
if [[ -n ${MULTIAXLE_BIN:-} ]]; then
  bin=$(realpath "$MULTIAXLE_BIN")
else
  # The test profile with the whole workspace's features: exactly the binary that
  # `cargo test --workspace` has just built, so this costs no build in CI.
  cargo build --quiet --profile test --workspace --bins
  target=${CARGO_TARGET_DIR:-target}
  [[ $target == /* ]] || target=$repo/$target
  bin=$target/debug/multiaxle
fi
[[ -x $bin ]] || fail "no multiaxle binary at $bin"

# --- Process bookkeeping --------------------------------------------------------------------
work=$(mktemp -d "${TMPDIR:-/tmp}/multiaxle-slurm.XXXXXX")
# munged wants every folder above its socket searchable by all.
chmod 711 "$work"
daemons=() # "pid:name", in start order
job=""

# alive PID: the process exists and is not a zombie.
alive() {
  [[ -n ${1:-} && -r /proc/$1/stat ]] || return 1
  local stat
  stat=$(<"/proc/$1/stat") 2>/dev/null || return 1
  stat=${stat##*) }
  [[ ${stat%% *} != Z ]]
}

# stop PID NAME: SIGTERM, up to 10 s, then SIGKILL; reaps it.
stop() {
  local pid=$1 name=$2 i
  if alive "$pid"; then
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < 100; i++)); do
      alive "$pid" || break
      sleep 0.1
    done
    if alive "$pid"; then
      say "$name (pid $pid) ignored SIGTERM for 10 s; SIGKILL"
      kill -KILL "$pid" 2>/dev/null || true
    fi
  fi
  wait "$pid" 2>/dev/null || true
}

# PIDs of processes that use the work folder (job steps, their programs) in their command
# line, working folder or open files, other than this shell, the daemons it started and
# their children (slurmctld's slurmscriptd). One grep and one find over /proc, so it costs
# little on a busy machine.
ours() {
  local skip=" $$ $BASHPID ${daemons[*]%%:*} " p parent
  {
    grep -laF -- "$work" /proc/[0-9]*/cmdline 2>/dev/null
    find /proc/[0-9]*/cwd /proc/[0-9]*/fd/ -maxdepth 1 -lname "$work*" 2>/dev/null
  } | cut -d/ -f3 | sort -un | while read -r p; do
    parent=$(awk '/^PPid:/ {print $2}' "/proc/$p/status" 2>/dev/null)
    [[ $skip == *" $p "* || $skip == *" ${parent:-x} "* ]] || echo "$p"
  done
}

cleanup() {
  local rc=$? i entry left
  set +e
  trap - EXIT INT TERM
  if [[ -n $job ]]; then
    timeout 10 scancel "$job" >/dev/null 2>&1
  fi
  # Job steps end on their own once cancelled: wait for them (15 s at most) before slurmd goes.
  i=$((SECONDS + 15))
  while [[ -n $(ours) ]] && ((SECONDS < i)); do
    sleep 0.2
  done
  for ((i = ${#daemons[@]} - 1; i >= 0; i--)); do
    entry=${daemons[i]}
    stop "${entry%%:*}" "${entry#*:}"
  done
  left=$(ours)
  if [[ -n $left ]]; then
    say "processes still using $work after the daemons stopped: $(echo $left); SIGKILL"
    kill -KILL $left 2>/dev/null
    rc=1
  fi
  if ((rc != 0)) && [[ -d $work ]]; then
    for f in "$work"/log/*.log; do
      [[ -s $f ]] && { say "--- last lines of $f"; tail -n 15 "$f" >&2; }
    done
  fi
  if [[ ${KEEP_WORK:-0} == 1 ]]; then
    say "kept $work"
  else
    rm -rf "$work"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# start NAME COMMAND...: starts a daemon in the foreground of a background job, logs to
# log/NAME.out, remembers its PID.
start() {
  local name=$1
  shift
  "$@" >"$work/log/$name.out" 2>&1 &
  daemons+=("$!:$name")
  last_pid=$!
}

# up NAME PID SECONDS CHECK...: waits until CHECK succeeds; an error if the daemon exits or
# SECONDS pass first. Returns 1 and prints why instead of failing, so a caller can expect it.
up() {
  local name=$1 pid=$2 limit=$3 end
  shift 3
  end=$((SECONDS + limit))
  until "$@" >/dev/null 2>&1; do
    if ! alive "$pid"; then
      say "$name exited during start-up; its last words:"
      tail -n 5 "$work/log/$name.out" >&2
      return 1
    fi
    if ((SECONDS >= end)); then
      say "$name did not come up within $limit s"
      tail -n 5 "$work/log/$name.out" >&2
      return 1
    fi
    sleep 0.1
  done
}

# A free TCP port on 127.0.0.1 and the one above it.
free_port_pair() {
  local p i
  for ((i = 0; i < 200; i++)); do
    p=$((20000 + RANDOM % 30000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null &&
      ! (exec 3<>"/dev/tcp/127.0.0.1/$((p + 1))") 2>/dev/null; then
      echo "$p"
      return
    fi
  done
  fail "no free port pair on 127.0.0.1"
}

mkdir -p "$work"/{log,munge,state,spool,results,bin}
chmod 711 "$work/munge"

# --- munged ---------------------------------------------------------------------------------
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
sock=$work/munge/munge.socket
start munged munged --foreground --force --socket="$sock" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/log/munged.log" \
  --seed-file="$work/munge/seed"
up munged "$last_pid" 15 sh -c "munge -n -S '$sock' | unmunge -S '$sock'" ||
  fail "munged did not start"

# --- slurm.conf -----------------------------------------------------------------------------
host=$(hostname -s 2>/dev/null || uname -n)
host=${host%%.*}
port=$(free_port_pair)
write_conf() { # write_conf FILE CONTROLLER_HOST
  cat >"$1" <<EOF
ClusterName=multiaxle-ci
SlurmctldHost=$2(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$sock,cred_expire=5
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
KillWait=2
MailProg=/bin/true
SchedulerParameters=sched_interval=1,bf_interval=1
NodeName=ci1 NodeAddr=127.0.0.1 CPUs=$(nproc)
PartitionName=ci Nodes=ci1 Default=YES MaxTime=INFINITE State=UP
EOF
}

# --- A controller that cannot start must fail fast, not hang ---------------------------------
write_conf "$work/broken.conf" "not-$host"
start slurmctld-broken slurmctld -D -f "$work/broken.conf"
broken_pid=$last_pid
if up slurmctld-broken "$broken_pid" 20 env SLURM_CONF="$work/broken.conf" scontrol ping; then
  fail "slurmctld came up with a controller host that is not this one"
fi
stop "$broken_pid" slurmctld-broken
say "ok: a slurmctld that cannot start is reported, not waited for"

# --- slurmctld and slurmd -------------------------------------------------------------------
export SLURM_CONF=$work/slurm.conf
write_conf "$SLURM_CONF" "$host"
start slurmctld slurmctld -D -f "$SLURM_CONF"
up slurmctld "$last_pid" 30 sh -c 'timeout 10 scontrol ping | grep -q UP' ||
  fail "slurmctld did not start (its log follows; KEEP_WORK=1 keeps the folder)"
start slurmd slurmd -D -f "$SLURM_CONF" -N ci1
up slurmd "$last_pid" 30 sh -c 'timeout 10 sinfo -h -n ci1 -o %T | grep -qx idle' ||
  fail "slurmd did not register node ci1 as idle"
say "ok: one-node cluster up ($(timeout 10 sinfo -h -o '%P %D %T %C'))"

# --- The plan, and the unsharded reference ---------------------------------------------------
# 2 drives × 61 friction values of the 8 s step steer: 122 runs, three shards of about 40.
plan=$work/plan.toml
cat >"$plan" <<EOF
name = "slurm-ci"
vehicle = "paper-8x8"
scenario = "$repo/scenarios/step-steer-40kmh-mu08.toml"

[[grid]]
param = "controller"
values = ["edrive", "mdrive"]

[[grid]]
param = "mu"
start = 0.3
stop = 0.9
step = 0.01
EOF
ln -s "$bin" "$work/bin/multiaxle"
export PATH=$work/bin:$PATH
timeout 300 multiaxle sweep "$plan" --jobs 2 --out "$work/reference" >/dev/null ||
  fail "the unsharded reference sweep failed"

# --- The job array --------------------------------------------------------------------------
shards=3
# The README's script as it is; sbatch options override its #SBATCH lines for this machine.
job=$(timeout 20 sbatch --parsable --array=1-$shards --cpus-per-task=1 --time=10 \
  --output="$work/log/task-%a.out" scripts/slurm-array.sh "$plan" "$work/results" --chunk-rows 2)
job=${job%%;*}
say "submitted array job $job ($shards tasks): sbatch --array=1-$shards scripts/slurm-array.sh"

state_of() { # state_of TASK: the task's job state (scontrol keeps finished jobs for 5 min)
  timeout 10 scontrol -o show job "${job}_$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -n 1 | cut -d= -f2
}
chunks_of() { # chunks_of TASK: finished chunks in the task's folder
  local f=$work/results/shard-$1/index.csv
  [[ -f $f ]] && echo $(($(wc -l <"$f") - 1)) || echo 0
}

# Requeue task 1 once it has finished chunks but is still running: Slurm kills it and starts
# it again, and the second attempt must resume from the chunks of the first.
end=$((SECONDS + 120))
until [[ $(state_of 1) == RUNNING && $(chunks_of 1) -ge 1 ]]; do
  [[ $(state_of 1) == COMPLETED ]] && fail "task 1 ended before it could be requeued; give the plan more runs"
  ((SECONDS < end)) || fail "task 1 did not start within 120 s: $(timeout 10 squeue -h -j "$job" 2>&1)"
  sleep 0.05
done
timeout 20 scontrol requeue "${job}_1" || fail "scontrol requeue ${job}_1 failed"
# A requeued job starts again once its credentials have expired (cred_expire above: 5 s
# instead of the default 120 s); starting it earlier on the same node makes slurmd refuse it
# ("Job credential revoked").
say "requeued task 1 mid-run (after $(chunks_of 1) chunks)"

end=$((SECONDS + 300))
while [[ -n $(timeout 10 squeue -h -j "$job" -o %i 2>/dev/null) ]]; do
  ((SECONDS < end)) || fail "the array job did not finish within 300 s"
  sleep 0.2
done
for k in $(seq 1 $shards); do
  s=$(state_of "$k")
  [[ $s == COMPLETED ]] || {
    cat "$work/log/task-$k.out" >&2
    fail "task $k ended $s"
  }
done
restarts=$(timeout 10 scontrol -o show job "${job}_1" | grep -o 'Restarts=[0-9]*' | cut -d= -f2)
((restarts >= 1)) || fail "task 1 was not restarted (Restarts=$restarts)"
# The second attempt found the first attempt's chunks: "N done before" with N > 0.
grep -q 'attempt 2' "$work/log/task-1.out" || fail "task 1's log shows no second attempt"
resumed=$(grep -o '[0-9]* done before' "$work/log/task-1.out" | tail -n 1 | cut -d' ' -f1)
rerun=$(grep -o '[0-9]* run now' "$work/log/task-1.out" | tail -n 1 | cut -d' ' -f1)
[[ -n $resumed && $resumed -gt 0 && -n $rerun && $rerun -gt 0 ]] ||
  fail "task 1's second attempt did not resume mid-run (log: $(cat "$work/log/task-1.out"))"
say "ok: all $shards tasks completed; task 1 restarted $restarts time(s): $resumed runs kept, $rerun run again"

# --- Merge ----------------------------------------------------------------------------------
multiaxle sweep merge --check "$work"/results/shard-* >/dev/null ||
  fail "sweep merge --check finds runs missing"
multiaxle sweep merge "$work"/results/shard-* --out "$work/results/all" >/dev/null
cmp "$work/reference/results.csv" "$work/results/all/results.csv" ||
  fail "the merged table differs from the unsharded one"
say "ok: merged table is byte-identical to the unsharded run ($(($(wc -l <"$work/results/all/results.csv") - 1)) rows)"
say "PASSED"
