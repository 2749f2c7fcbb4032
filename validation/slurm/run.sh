#!/usr/bin/env bash
# validation/slurm/run.sh: proves that `beltsim-rapier sweep --emit-slurm` works on a real Slurm.
#
# On a Debian machine, as root: installs Debian's slurm-wlm and munge, starts a one-node cluster
# on this host (munged, its key, slurm.conf and all state in a temp dir; the packages' own configs
# are not used and their daemons are not started), emits the Slurm
# job array of a small sweep (6 points, 3 array tasks), submits it with sbatch, cancels task 0
# after its first point and resubmits the script (task 0 must resume, the others run nothing),
# runs the same sweep locally without shards and checks that the merged shard results equal the
# local ones point by point, and that `analyze` fits the same from both.
# Prints PASS or FAIL; exits non-zero on failure. The daemons are stopped at exit.
#
#   sudo bash validation/slurm/run.sh                      # binary: target/release/beltsim-rapier
#   sudo BELTSIM_BIN=/path/to/beltsim-rapier bash validation/slurm/run.sh
#
# Environment: BELTSIM_BIN (the binary to test), KEEP=1 (keep the temp dir even on PASS).
# Takes about 3 minutes on 2 busy cores. Not part of CI.
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BIN_SRC=${BELTSIM_BIN:-$REPO/target/release/beltsim-rapier}
TASKS=3   # 6 points: 2 per task (the kill test needs 2 in task 0)

say() { printf '[%s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
die() { say "FAIL: $*"; exit 1; }

[[ $EUID -eq 0 ]] || { echo "run as root: sudo bash $0" >&2; exit 2; }
[[ -x $BIN_SRC ]] || { echo "no binary at $BIN_SRC: cargo build --release, or set BELTSIM_BIN" >&2; exit 2; }

T=$(mktemp -d /tmp/beltsim-slurm.XXXXXX)
chmod 755 "$T"
PIDS=()            # daemons started here, stopped in this order at exit
POLICY_CREATED=0   # 1 if this script created /usr/sbin/policy-rc.d
JOB=""

cleanup() {
    local rc=$?
    set +e
    if [[ $rc -ne 0 && -f $T/log/slurmctld.log ]]; then
        tail -n 12 "$T/log/slurmctld.log" "$T/log/slurmd.log" 2>/dev/null | sed 's/^/    /'
    fi
    if [[ -n $JOB ]] && squeue -h -j "$JOB" 2>/dev/null | grep -q .; then
        say "cancelling job $JOB"
        scancel "$JOB"; sleep 2
    fi
    for pid in "${PIDS[@]}"; do
        kill -TERM "$pid" 2>/dev/null || continue
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
        kill -KILL "$pid" 2>/dev/null
    done
    [[ ${#PIDS[@]} -gt 0 ]] && say "daemons stopped (pids ${PIDS[*]})"
    [[ $POLICY_CREATED == 1 ]] && rm -f /usr/sbin/policy-rc.d
    if [[ $rc -ne 0 || ${KEEP:-0} == 1 ]]; then
        say "kept $T (logs: $T/log)"
    else
        rm -rf "$T"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

say "$(date -u +"%Y-%m-%d %H:%M:%S UTC"): beltsim-rapier Slurm check; host $(hostname), $(nproc) CPUs; temp dir $T"

# ---- 1. packages -------------------------------------------------------------------------------
missing=()
for c in slurmctld slurmd sbatch munged python3; do command -v "$c" >/dev/null || missing+=("$c"); done
if [[ ${#missing[@]} -gt 0 ]]; then
    pkgs=(slurm-wlm munge)
    command -v python3 >/dev/null || pkgs+=(python3)
    say "missing ${missing[*]}: installing ${pkgs[*]}"
    # Keep the packages' init scripts from starting daemons of their own with /etc configs.
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d
        chmod 755 /usr/sbin/policy-rc.d
        POLICY_CREATED=1
    fi
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq \
        --no-install-recommends "${pkgs[@]}" > "$T/apt.log" 2>&1 \
        || { tail -20 "$T/apt.log"; die "apt-get install failed"; }
fi
say "installed: $(dpkg-query -W -f '${Package} ${Version}  ' slurm-wlm slurmctld slurmd slurm-client munge)"
say "slurm: $(slurmctld -V); munge: $(munged --version 2>&1 | head -1)"

mkdir -p "$T/log" "$T/munge" "$T/state" "$T/spool" "$T/run" "$T/bin" "$T/sweep"
# The binary that the jobs run: a private copy, so that a rebuild meanwhile changes nothing.
cp "$BIN_SRC" "$T/bin/beltsim-rapier"
BIN=$T/bin/beltsim-rapier
say "binary: $BIN_SRC ($("$BIN" --version), sha256 $(sha256sum "$BIN" | cut -c1-16)), copied to $BIN"
say "repo HEAD (the binary may be older): $REPO at $(git -C "$REPO" log -1 --format='%h %s' 2>/dev/null || echo '(not a git tree)')"

# ---- 2. munge and a one-node cluster ------------------------------------------------------------
chmod 700 "$T/munge"
mungekey --create --keyfile="$T/munge/munge.key"
chmod 400 "$T/munge/munge.key"
SOCK=$T/munge/munge.socket
munged --foreground --force --key-file="$T/munge/munge.key" --socket="$SOCK" \
    --pid-file="$T/munge/munged.pid" --log-file="$T/log/munged.log" \
    --seed-file="$T/munge/munged.seed" > "$T/log/munged.out" 2>&1 &
PIDS=($! "${PIDS[@]}")
for _ in $(seq 50); do [[ -S $SOCK ]] && break; sleep 0.2; done
munge -n -S "$SOCK" | unmunge -S "$SOCK" > /dev/null || die "munged does not answer on $SOCK"
say "munged up (pid ${PIDS[0]}), credential round trip ok"

HOST=$(hostname -s)
CPUS=$(nproc)
MEM=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -1)
export SLURM_CONF=$T/slurm.conf
cat > "$SLURM_CONF" <<EOF
ClusterName=beltsim-check
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/run/slurmctld.pid
SlurmdPidFile=$T/run/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=check Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
say "slurm.conf ($SLURM_CONF):"
sed 's/^/    /' "$SLURM_CONF"

slurmctld -D -f "$SLURM_CONF" > "$T/log/slurmctld.out" 2>&1 &
PIDS=($! "${PIDS[@]}")
slurmd -D -f "$SLURM_CONF" > "$T/log/slurmd.out" 2>&1 &
PIDS=($! "${PIDS[@]}")
state=""
for _ in $(seq 60); do
    state=$(sinfo -h -N -n "$HOST" -o '%t' 2>/dev/null || true)
    [[ $state == idle ]] && break
    sleep 1
done
if [[ $state != idle ]]; then
    tail -20 "$T/log/slurmctld.log" "$T/log/slurmd.log" 2>/dev/null
    die "node $HOST not idle after 60 s (state: '${state:-none}')"
fi
say "slurmctld (pid ${PIDS[1]}) and slurmd (pid ${PIDS[0]}) up; sbatch: $(sbatch --version); sinfo:"
sinfo | sed 's/^/    /'
sinfo -h -N -o '    node %N: %t, CPUs=%c, RealMemory=%m MB'

# ---- 3. a small sweep, emitted as a Slurm job array and submitted -------------------------------
SWEEP=$T/sweep/slurm-check.json
cat > "$SWEEP" <<'EOF'
{ "name": "slurm-check", "engine": "reference",
  "set": { "disks.count": 300, "run.max_exits": null, "run.max_time": 300.0,
           "measure.transient_exits": 15, "measure.min_pile": 100, "measure.batches": 6 },
  "grid": { "barrier.aperture": [6, 10], "belt.velocity": [0.2, 1, 6] } }
EOF
say "sweep file $SWEEP:"
sed 's/^/    /' "$SWEEP"

SHARDS=$T/slurm-out
"$BIN" sweep "$SWEEP" --emit-slurm --array "$TASKS" --out "$SHARDS"
say "emitted $SHARDS/sweep.slurm:"
sed 's/^/    /' "$SHARDS/sweep.slurm"

# Waits until job array $1 has left the queue (at most $2 s); calls `$3` (if given) every 0.5 s.
wait_array() {
    local job=$1 limit=$2 hook=${3:-} start shown=0
    start=$(date +%s)
    while squeue -h -j "$job" 2>/dev/null | grep -q .; do
        if [[ $shown == 0 ]] && squeue -h -j "$job" -t R 2>/dev/null | grep -q .; then
            say "squeue:"; squeue -j "$job" | sed 's/^/    /'; shown=1
        fi
        [[ -n $hook ]] && $hook
        (( $(date +%s) - start < limit )) || die "job $job not done after $limit s"
        sleep 0.5
    done
}
# Prints the final state of each task of job array $1 and writes "TASK STATE" lines to $2.
array_states() {
    scontrol -o show job "$1" > "$T/log/job-$1.txt" || die "scontrol show job $1 failed"
    sed -n 's/.*\(JobId=[0-9]* ArrayJobId=[0-9]* ArrayTaskId=[0-9-]*\).*\(JobState=[A-Z_]*\).*\(ExitCode=[0-9:]*\).*/    \1 \2 \3/p' \
        "$T/log/job-$1.txt"
    sed -n 's/.*ArrayTaskId=\([0-9]*\) .*JobState=\([A-Z_]*\).*/\1 \2/p' "$T/log/job-$1.txt" | sort -n > "$2"
}
show_outputs() {
    local f
    for f in "$SHARDS"/slurm-"$1"_*.out; do say "$(basename "$f"):"; sed 's/^/    /' "$f"; done
}

# Kill test (the script says a killed task resumes when resubmitted): task 0 is cancelled with
# scancel once it has recorded its first point, while it runs its second.
S0=$SHARDS/results.shard-0-of-$TASKS.jsonl
KILLED=0
kill_task0() {
    if [[ $KILLED == 0 && -f $S0 ]] && (( $(wc -l < "$S0") >= 1 )); then
        (( $(wc -l < "$S0") == 1 )) || die "task 0 finished its shard before it could be killed"
        scancel "${JOB}_0"
        KILLED=1
        say "scancel ${JOB}_0: task 0 cancelled after its first point, during its second"
    fi
}

# Submitted from another directory, as a user would: the script must not depend on the cwd.
t0=$(date +%s)
JOB=$(cd / && sbatch --parsable "$SHARDS/sweep.slurm")
JOB=${JOB%%;*}
say "sbatch: submitted job array $JOB"
wait_array "$JOB" 1800 kill_task0
t_first=$(( $(date +%s) - t0 ))
[[ $KILLED == 1 ]] || die "task 0 was never seen with one point recorded; kill test not done"
say "job array $JOB done in ${t_first} s; final states (scontrol):"
array_states "$JOB" "$T/log/states-1.txt"
show_outputs "$JOB"
for i in $(seq 0 $((TASKS - 1))); do
    want=COMPLETED; [[ $i == 0 ]] && want=CANCELLED
    grep -qx "$i $want" "$T/log/states-1.txt" || die "task $i: state not $want"
done
(( $(wc -l < "$S0") == 1 )) || die "cancelled task 0 recorded $(wc -l < "$S0") points, expected 1"
mkdir -p "$T/before"; cp "$SHARDS"/results.shard-*.jsonl "$T/before/"

# Resubmitted as is: task 0 must run only its missing point, the others nothing.
t1=$(date +%s)
JOB=$(cd / && sbatch --parsable "$SHARDS/sweep.slurm"); JOB=${JOB%%;*}
say "resubmitted the same script: job array $JOB"
wait_array "$JOB" 1800
t_resub=$(( $(date +%s) - t1 ))
say "job array $JOB done in ${t_resub} s; final states (scontrol):"
array_states "$JOB" "$T/log/states-2.txt"
show_outputs "$JOB"
JOB2=$JOB; JOB=""
for i in $(seq 0 $((TASKS - 1))); do
    grep -qx "$i COMPLETED" "$T/log/states-2.txt" || die "resubmitted task $i: not COMPLETED"
done
grep -q '2 points in this shard, 1 already done, 1 to run' "$SHARDS/slurm-${JOB2}_0.out" \
    || die "resubmitted task 0 did not resume with 1 point done and 1 to run"
for i in $(seq 1 $((TASKS - 1))); do
    grep -q ', 0 to run on' "$SHARDS/slurm-${JOB2}_$i.out" || die "resubmitted task $i ran points again"
    cmp -s "$T/before/results.shard-$i-of-$TASKS.jsonl" "$SHARDS/results.shard-$i-of-$TASKS.jsonl" \
        || die "resubmitted task $i changed its results file"
done
[[ $(head -1 "$S0") == "$(cat "$T/before/results.shard-0-of-$TASKS.jsonl")" ]] && (( $(wc -l < "$S0") == 2 )) \
    || die "resumed task 0: results file is not its first point plus one new line"
t_array=$((t_first + t_resub))
say "resume: task 0 ran only its missing point; tasks 1..$((TASKS - 1)) ran nothing and left their files as they were"

# ---- 4. the same sweep locally, and the comparison ----------------------------------------------
LOCAL=$T/local
t0=$(date +%s)
"$BIN" sweep "$SWEEP" --jobs "$CPUS" --out "$LOCAL"
t_local=$(( $(date +%s) - t0 ))
say "local sweep done in ${t_local} s"

python3 - "$SHARDS" "$LOCAL/results.jsonl" "$TASKS" <<'EOF' || die "the Slurm shards do not reproduce the local sweep"
import glob, json, os, sys
shard_dir, local_path, tasks = sys.argv[1], sys.argv[2], int(sys.argv[3])
# Fields that depend on the machine's load or on which process settled the pack, not on physics.
TIMING = {("summary", "wall_seconds"), ("summary", "particle_steps_per_second"),
          ("pack", "source")}

def strip(line):
    for a, b in TIMING:
        line.get(a, {}).pop(b, None)
    return line

def load(path, where):
    out = {}
    for n, text in enumerate(open(path).read().splitlines(), 1):
        v = json.loads(text)
        i = v["index"]
        if i in out:
            print(f"  problem: point {i} twice ({where}, line {n})")
            sys.exit(1)
        out[i] = v
    return out

problems = []
files = sorted(glob.glob(os.path.join(shard_dir, "results.shard-*.jsonl")))
expect = [os.path.join(shard_dir, f"results.shard-{i}-of-{tasks}.jsonl") for i in range(tasks)]
if files != sorted(expect):
    problems.append(f"shard files {[os.path.basename(f) for f in files]}, "
                    f"expected {[os.path.basename(f) for f in expect]}")
merged = {}
for shard, f in enumerate(expect):
    if not os.path.exists(f):
        continue
    for i, v in load(f, os.path.basename(f)).items():
        if i % tasks != shard:
            problems.append(f"point {i} in {os.path.basename(f)}, not its shard")
        if i in merged:
            problems.append(f"point {i} in two shard files")
        merged[i] = v
local = load(local_path, "local")
if sorted(merged) != sorted(local):
    problems.append(f"indices: shards {sorted(merged)}, local {sorted(local)}")
print(f"{'index':>5}  {'point':<42} {'Q shards':>20} {'Q local':>20}  same")
for i in sorted(set(merged) | set(local)):
    s, l = merged.get(i), local.get(i)
    q = lambda v: f"{v['summary']['flow_rate']:.15g}" if v else "-"
    point = json.dumps((s or l)["point"], separators=(",", ":"))
    same = s is not None and l is not None and strip(s) == strip(l)
    if s is not None and l is not None and not same:
        diff = sorted(k for k in set(s["summary"]) | set(l["summary"])
                      if s["summary"].get(k) != l["summary"].get(k))
        problems.append(f"point {i}: differs in {diff or 'fields outside summary'}")
    print(f"{i:>5}  {point:<42} {q(s):>20} {q(l):>20}  {'yes' if same else 'NO'}")
print(f"compared {len(merged)} shard points with {len(local)} local points, all fields "
      f"except {', '.join('.'.join(t) for t in sorted(TIMING))}")
if problems:
    for p in problems:
        print("  problem:", p)
    sys.exit(1)
EOF

# The emitted script's comment: `analyze` reads the shards together. Its fits must be those of the
# local results (fits.json equal but for the list of input files).
"$BIN" analyze "$SHARDS"/results.shard-*.jsonl --out "$T/analyze-shards" > "$T/log/analyze-shards.txt"
"$BIN" analyze "$LOCAL/results.jsonl" --out "$T/analyze-local" > "$T/log/analyze-local.txt"
python3 - "$T/analyze-shards/fits.json" "$T/analyze-local/fits.json" <<'EOF' || die "analyze fits other values from the shards than from the local results"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
a.pop("inputs"); b.pop("inputs")
if a != b:
    sys.exit(1)
print("analyze: fits.json from the shards equals fits.json from the local results (but for inputs)")
EOF

say "PASS: $TASKS Slurm array tasks (${t_first} s, killed task resumed in ${t_resub} s) reproduce the local sweep (${t_local} s) point by point"
