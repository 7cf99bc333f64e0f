#!/usr/bin/env bash
# ctest `slurm_eval` (label slurm): `ironkit eval --slurm` on a real one-node Slurm cluster.
# Starts munged, slurmctld and slurmd (Debian 12's munge + slurm-wlm, installed by
# scripts/install-deps.sh) in a scratch folder with their own socket, ports, state and logs;
# generates 24 small scans (+ 6 tuning scans) with `ironkit synth`; then
#   1. evaluates them in one process and as Slurm jobs: a tuning array of 4 tuning shards, a
#      tune-merge job (afterok), an array of 4 shards after it, a merge job afterok, a watch job
#      afterany. The tuning ran as 4 array tasks, its thresholds file and sweep equal the
#      one-process run's (but command, machine and date), and the merged report equals the
#      one-process run (results.json and results.csv, but timings, machine, command and notes);
#   2. submits again and kills one array task mid-way (scancel, after its first finished scan):
#      the watch job resubmits that shard with --resume, which redoes only its unfinished scans,
#      and the new merge job's report equals the one-process run again;
#   3. submits again and cancels tuning task 1 at once: the watch job resubmits that tuning
#      shard, the tune merge and every shard, and the report and thresholds equal one process.
# Every wait is bounded; the daemons are stopped by pid when the script ends. Exits 77 (ctest:
# skipped) with a message when the Slurm or munge binaries are absent or not run as root.
# Usage: slurm_eval_test.sh IRONKIT_BINARY   (IRONKIT_KEEP_SCRATCH=1 keeps the scratch folder)
set -euo pipefail
IRONKIT=$(readlink -f "$1")
PY=/usr/bin/python3
for b in /usr/sbin/slurmctld /usr/sbin/slurmd /usr/sbin/munged sbatch squeue scancel; do
  if ! command -v "$b" >/dev/null 2>&1; then
    echo "SKIP: $b not found (Debian: apt-get install slurm-wlm munge, as scripts/install-deps.sh does)"
    exit 77
  fi
done
if [ "$(id -u)" != 0 ]; then
  echo "SKIP: the throw-away Slurm cluster runs its daemons as root; run as root"
  exit 77
fi

SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/ironkit_slurm.XXXXXX")  # TMPDIR: under the build tree in ctest
export SLURM_CONF=$SCRATCH/slurm.conf
stop_daemons() {
  set +e
  squeue -h -o %i 2>/dev/null | xargs -r scancel 2>/dev/null
  for f in slurmd.pid slurmctld.pid munge/munged.pid; do
    [ -f "$SCRATCH/$f" ] || continue
    pid=$(cat "$SCRATCH/$f")
    kill "$pid" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  if [ "${IRONKIT_KEEP_SCRATCH:-0}" = 1 ]; then echo "scratch kept: $SCRATCH"; else rm -rf "$SCRATCH"; fi
}
trap stop_daemons EXIT
fail() {
  echo "FAIL: $*"
  squeue 2>&1 | head -20
  for f in "$SCRATCH"/*/slurm/logs/*.out; do [ -f "$f" ] && { echo "--- $f"; tail -5 "$f"; }; done
  tail -20 "$SCRATCH/ctld.log" 2>/dev/null
  exit 1
}

# --- a one-node cluster (see ../shared/slurm-local.md) ---
mkdir -p "$SCRATCH/munge" "$SCRATCH/state" "$SCRATCH/spool"
chmod 755 "$SCRATCH" "$SCRATCH/munge"
dd if=/dev/urandom of="$SCRATCH/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$SCRATCH/munge/munge.key"
/usr/sbin/munged --force --socket="$SCRATCH/munge/socket" --key-file="$SCRATCH/munge/munge.key" \
  --log-file="$SCRATCH/munge/munged.log" --pid-file="$SCRATCH/munge/munged.pid" \
  --seed-file="$SCRATCH/munge/munged.seed"
host=$(hostname -s)
port=$((20000 + ($$ % 20000) * 2))
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
cat >"$SLURM_CONF" <<EOF
ClusterName=ironkit$$
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SCRATCH/munge/socket
CredType=cred/munge
StateSaveLocation=$SCRATCH/state
SlurmdSpoolDir=$SCRATCH/spool
SlurmctldPidFile=$SCRATCH/slurmctld.pid
SlurmdPidFile=$SCRATCH/slurmd.pid
SlurmctldLogFile=$SCRATCH/ctld.log
SlurmdLogFile=$SCRATCH/d.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=600
KillWait=10
NodeName=$host CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
/usr/sbin/slurmctld -f "$SLURM_CONF"
/usr/sbin/slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 0.2; done
sinfo -h -o %T | grep -q idle || fail "the node did not come up idle"
echo "cluster up: $(sinfo -h -o '%P %D %T %c')"

# --- data: 24 small scans, 6 tuning scans ---
"$IRONKIT" synth "$SCRATCH/data" --preset mixed --count 24 --points 15000 -q
"$IRONKIT" synth "$SCRATCH/tune" --preset tune --count 6 --seed 5 --points 15000 -q
# surface_variation: a baseline that is tuned (wild keeps the paper's band, height is no band)
COMMON=("$SCRATCH/data" --tune "$SCRATCH/tune" --descriptors wild,height,surface_variation --no-figures -q)
t0=$(date +%s.%N)
"$IRONKIT" eval "${COMMON[@]}" -o "$SCRATCH/one"
echo "one process: $(awk "BEGIN {print $(date +%s.%N) - $t0}") s"

compare() {  # merged folder vs the one-process folder
  "$PY" - "$SCRATCH/one" "$1" <<'EOF'
import csv, json, sys
def stable(d):
    j = json.load(open(d + "/results.json"))
    for k in ("machine", "command", "notes"): j.pop(k, None)
    for s in j["scans"]:
        for e in s["descriptors"].values():
            e.pop("descriptor_time_s", None); e.pop("total_time_s", None)
    for s in j["summary"].values():
        s.pop("mean_descriptor_time_s", None); s.pop("mean_total_time_s", None)
    return j
def rows(d):
    r = list(csv.reader(open(d + "/results.csv")))
    drop = {r[0].index("descriptor_time_s"), r[0].index("total_time_s")}
    return [[c for i, c in enumerate(row) if i not in drop] for row in r]
a, b = stable(sys.argv[1]), stable(sys.argv[2])
if a != b:
    for k in a:
        if a.get(k) != b.get(k): print("differs:", k)
    sys.exit("merged results.json differs from the one-process run")
if rows(sys.argv[1]) != rows(sys.argv[2]): sys.exit("merged results.csv differs from the one-process run")
print("merged == one process:", len(a["scans"]), "scans,",
      {d: s["mean_jsi"] for d, s in a["summary"].items()})
EOF
}

check_tuning() {  # OUT: every tuning scan once in 4 complete tuning shard logs; thresholds == one process
  "$PY" - "$SCRATCH/one" "$1" <<'EOF'
import glob, json, sys
one, s1 = sys.argv[1], sys.argv[2]
logs = sorted(glob.glob(s1 + "/tune-shards/shard-*-of-04.jsonl"))
assert len(logs) == 4, logs
scans = []
for f in logs:
    lines = [json.loads(l) for l in open(f)]
    assert lines[-1]["kind"] == "done", f + " incomplete"
    scans += [l["scan"] for l in lines if l["kind"] == "scan"]
assert len(scans) == len(set(scans)) == 6, scans
def stable(d):
    j = json.load(open(d + "/thresholds.json"))
    for k in ("command", "machine", "created_utc"): j.pop(k)
    return j
a, b = stable(one), stable(s1)
assert a == b, f"thresholds differ:\n{a}\n{b}"
assert a["thresholds"]["surface_variation"]["source"].startswith("tuned on"), a["thresholds"]
assert open(one + "/threshold_sweep.csv").read() == open(s1 + "/threshold_sweep.csv").read(), "sweep differs"
print("tuning array of 4 == one process:", {d: (t["lower"], t["upper"]) for d, t in a["thresholds"].items()})
EOF
}

wait_merged() {  # OUT TIMEOUT_S: the merge wrote the report and no job is left
  local deadline=$(($(date +%s) + $2))
  while [ "$(date +%s)" -lt "$deadline" ]; do
    if [ -f "$1/results.json" ] && [ -z "$(squeue -h -o %i)" ]; then return 0; fi
    sleep 0.5
  done
  fail "no merged report in $1 within $2 s"
}

# --- 1. an array of 4 shards, merged ---
t0=$(date +%s.%N)
"$IRONKIT" eval "${COMMON[@]}" -o "$SCRATCH/s1" --slurm --array-size 4 | tee "$SCRATCH/s1.submit"
grep -q "^shards job [0-9]*" "$SCRATCH/s1.submit" || fail "no array job id printed"
grep -q "^merge job [0-9]*" "$SCRATCH/s1.submit" || fail "no merge job id printed"
wait_merged "$SCRATCH/s1" 240
echo "slurm array of 4: $(awk "BEGIN {print $(date +%s.%N) - $t0}") s"
compare "$SCRATCH/s1" || fail "run 1"
# The tuning ran as an array of 4 tasks (one log per task, one tuning shard log each, every
# tuning scan once) and the tune merge chose what one process chose.
grep -q "^tune [0-9]* array 1-4 of 4 tuning shards" "$SCRATCH/s1/slurm/jobs.txt" || fail "no tuning array: $(cat "$SCRATCH/s1/slurm/jobs.txt")"
grep -q "^tune-merge [0-9]*" "$SCRATCH/s1/slurm/jobs.txt" || fail "no tune-merge job"
tune_array=$(awk '/^tune / {print $2; exit}' "$SCRATCH/s1/slurm/jobs.txt")
for i in 1 2 3 4; do
  [ -f "$SCRATCH/s1/slurm/logs/tune-${tune_array}_$i.out" ] || fail "no log of tuning array task ${tune_array}_$i"
done
check_tuning "$SCRATCH/s1" || fail "run 1: the tuning"
[ "$(grep -c '^shards' "$SCRATCH/s1/slurm/jobs.txt")" = 1 ] || fail "run 1 resubmitted shards though none failed"

# --- 2. one task killed mid-way, resubmitted with --resume (up to 3 tries to catch one) ---
killed=""
for attempt in 1 2 3; do
  rm -rf "$SCRATCH/s2"
  "$IRONKIT" eval "${COMMON[@]}" -o "$SCRATCH/s2" --slurm --array-size 4 | tee "$SCRATCH/s2.submit"
  array=$(awk '/^shards job/ {print $3; exit}' "$SCRATCH/s2.submit" | tr -d :)
  deadline=$(($(date +%s) + 180))
  while [ -z "$killed" ] && [ "$(date +%s)" -lt "$deadline" ]; do
    for i in 1 2 3 4; do
      log="$SCRATCH/s2/shards/shard-0$i-of-04.jsonl"
      [ -f "$log" ] || continue
      n=$(grep -c '"kind":"scan"' "$log" || true)
      total=$(head -1 "$log" | grep -o '"scans_in_shard":[0-9]*' | cut -d: -f2)
      if [ "$n" -ge 1 ] && [ "${total:-0}" -ge $((n + 3)) ] && ! grep -q '"kind":"done"' "$log"; then
        scancel "${array}_$i"
        killed=$i
        echo "killed task ${array}_$i after $n of $total scans"
        break
      fi
    done
    [ -z "$(squeue -h -o %i)" ] && break
    sleep 0.02
  done
  wait_merged "$SCRATCH/s2" 240
  if [ -n "$killed" ]; then
    # scancel is asynchronous: under load the task may finish its scans before the signal
    # lands. Then it was not interrupted (one header, a "done" line, nothing resubmitted).
    log="$SCRATCH/s2/shards/shard-0$killed-of-04.jsonl"
    if [ "$(grep -c '"kind":"header"' "$log")" = 1 ] && grep -q '"kind":"done"' "$log" &&
       ! grep -q "^shards .* array $killed of 4" "$SCRATCH/s2/slurm/jobs.txt"; then
      echo "attempt $attempt: task $killed finished before the cancel landed; again"
      killed=""
      continue
    fi
    break
  fi
  echo "attempt $attempt: every shard finished before one was caught mid-way; again"
done
[ -n "$killed" ] || fail "no task was caught mid-way in 3 tries (every shard finished too fast)"
compare "$SCRATCH/s2" || fail "run 2"
grep -q "^shards .* array $killed of 4" "$SCRATCH/s2/slurm/jobs.txt" || fail "shard $killed was not resubmitted: $(cat "$SCRATCH/s2/slurm/jobs.txt")"
"$PY" - "$SCRATCH/s2/shards/shard-0$killed-of-04.jsonl" <<'EOF' || fail "the resubmitted shard's log"
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
heads = [l for l in lines if l["kind"] == "header"]
scans = [l["scan"] for l in lines if l["kind"] == "scan"]
assert len(heads) == 2, f"{len(heads)} headers: the resubmitted task did not resume"
assert len(scans) == len(set(scans)) == heads[0]["scans_in_shard"], "a scan redone or missing"
assert heads[1]["resumed_scans"] >= 1, "the resumed task redid the finished scans"
print(f"shard resumed: {heads[1]['resumed_scans']} of {len(scans)} scans kept from the killed task")
EOF

# --- 3. a tuning task cancelled: the watch job resubmits it, the tune merge and the shards ---
for attempt in 1 2 3; do
  rm -rf "$SCRATCH/s3"
  "$IRONKIT" eval "${COMMON[@]}" -o "$SCRATCH/s3" --slurm --array-size 4 >"$SCRATCH/s3.submit"
  tune_array=$(awk '/^tune job/ {print $3; exit}' "$SCRATCH/s3.submit" | tr -d :)
  scancel "${tune_array}_1"
  wait_merged "$SCRATCH/s3" 240
  grep -q "^tune [0-9]* array 1 of 4 tuning shards" "$SCRATCH/s3/slurm/jobs.txt" && break
  echo "attempt $attempt: tuning task 1 finished before the cancel landed; again"
done
grep -q "^tune [0-9]* array 1 of 4 tuning shards" "$SCRATCH/s3/slurm/jobs.txt" ||
  fail "tuning shard 1 was not resubmitted: $(cat "$SCRATCH/s3/slurm/jobs.txt")"
compare "$SCRATCH/s3" || fail "run 3"
check_tuning "$SCRATCH/s3" || fail "run 3: the tuning"
echo "tuning task cancelled and resubmitted: $(grep -c '^tune ' "$SCRATCH/s3/slurm/jobs.txt") tuning submissions, report == one process"
echo "PASS"
