#!/usr/bin/env bash
# Tests of tools/cluster/ (docs/cluster.md): a `wri batch` study run as N shards and merged equals
# the single-process run byte for byte; the merge refuses a missing, duplicated or unknown case;
# GNU parallel (the real one when installed, else tests/cluster/stub-parallel) and the Slurm job
# array (against tests/cluster/stub-slurm/sbatch, which runs the tasks here) restart only the
# failed shards.
#
#   tests/cluster/test_cluster.sh merge|parallel|slurm|slurm-real   (ctest: test_cluster_*; WRI_BINARY set)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(cd "$here/../.." && pwd)
tools=$top/tools/cluster
wri=${WRI_BINARY:?WRI_BINARY is not set (ctest sets it to the built wri)}
work=$(mktemp -d "${TMPDIR:-/tmp}/wri_test_cluster.XXXXXX")
trap 'rm -rf "$work"' EXIT
failures=0
# tools/cluster/wri-merge runs on the python3 first on PATH; the system's is taken here when there
# is one (a version manager's shim first on PATH costs about a second per call).
if [[ -x /usr/bin/python3 ]]; then
  mkdir "$work/bin" && ln -s /usr/bin/python3 "$work/bin/python3" && PATH=$work/bin:$PATH
fi
check() {  # check DESCRIPTION COMMAND...
  local what=$1
  shift
  if "$@"; then echo "ok: $what"; else echo "FAILED: $what" >&2; failures=$((failures + 1)); fi
}
contains() { grep -qF -- "$2" <<< "$1"; }

# The study: 7 cases (so 3 shards are uneven), iterative and harmonic balance, systems by path and
# inline, one blank line (not counted as a case).
cases=$work/study.jsonl
c=$top/validation/cases
cat > "$cases" <<EOF
{"id": "bilinear-Y", "system": "$c/thesis-bilinear.json", "base_amplitude": [0.05e-3, 0.5e-3], "freq": "5:80:30:log"}
{"id": "typeB-g", "system": "$c/typeB-masing23.json", "base_accel": "0.5g,1g", "freq": "5:200:40:log"}
{"id": "typeB-Y", "system": "$c/typeB-masing23.json", "base_amplitude": "0.075e-3", "freq": "5:100:25"}

{"id": "inline", "system": {"mass_kg": 2.59, "isolators": 4, "isolator": {"model": "masing", "k_inf": 5000, "elements": [{"k": 55000, "slip_force": 0.75}]}}, "base_accel": "0.5g", "freq": "5:80:30"}
{"id": "hbm-bilinear", "system": "$c/thesis-bilinear.json", "solver": "hbm", "harmonics": 3, "base_amplitude": [0.3e-3], "freq": "10:60:12"}
{"id": "force", "system": "$c/thesis-bilinear.json", "force": "0.5", "freq": "5:80:20:log"}
{"id": "typeB-table", "system": "$c/typeB-table.json", "base_amplitude": "0.1e-3", "freq": "5:100:20:log"}
EOF
ids=(bilinear-Y typeB-g typeB-Y inline hbm-bilinear force typeB-table)
"$wri" batch "$cases" --out "$work/single" 2> "$work/single.log" || { cat "$work/single.log" >&2; exit 1; }
[[ $(ls "$work/single" | wc -l) == 7 ]] || { echo "the single run did not write 7 results" >&2; exit 1; }
same_as_single() { diff -r "$work/single" "$1" > "$work/diff.txt"; }

test_merge() {
  local n
  for n in 1 3 7 9; do  # 9 > 7 cases: two shards have none
    local dirs=()
    for ((i = 0; i < n; ++i)); do
      "$wri" batch "$cases" --out "$work/n$n/shard-$i" --shard "$i/$n" 2>> "$work/n$n.log"
      dirs+=("$work/n$n/shard-$i")
    done
    check "N = $n: the merged shards equal the single run byte for byte" \
      bash -c '"$0" "$1" "${@:3}" --out "$2" 2>/dev/null' "$tools/wri-merge" "$cases" "$work/n$n/merged" "${dirs[@]}"
    check "N = $n: same files, same bytes" same_as_single "$work/n$n/merged"
  done
  local d=$work/n3 out
  # a missing case: named with its line and its shard; nothing written
  mv "$d/shard-1/typeB-g.csv" "$work/typeB-g.csv"
  out=$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,2} --out "$work/m1" --shards 3 2>&1) && rc=0 || rc=$?
  check "a missing case is refused (exit 1)" test "$rc" = 1
  check "... naming it, its line and its shard" contains "$out" \
    "missing: case 'typeB-g' ($cases:2) (shard 1/3) has no result in any folder"
  check "... and says how many cases are complete" contains "$out" "not merged: 6 of 7 cases have exactly one result"
  check "... and writes nothing" test ! -e "$work/m1"
  check "--missing-shards names the shard to rerun" test "$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,2} \
    --missing-shards 3)" = 1
  mv "$work/typeB-g.csv" "$d/shard-1/"
  check "--missing-shards prints nothing when every case is present" \
    test -z "$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,2} --missing-shards 3)"
  # a duplicated case (the study run with two shard counts into one set of folders)
  cp "$d/shard-0/bilinear-Y.csv" "$d/shard-2/"
  out=$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,2} --out "$work/m2" 2>&1) && rc=0 || rc=$?
  check "a duplicated case is refused" test "$rc" = 1
  check "... naming both folders" contains "$out" \
    "duplicated: case 'bilinear-Y' ($cases:1) has a result in 2 folders: $d/shard-0, $d/shard-2"
  out=$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,2} --missing-shards 3 2>&1) && rc=0 || rc=$?
  check "--missing-shards refuses a duplicated case too" test "$rc" = 1
  rm "$d/shard-2/bilinear-Y.csv"
  out=$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,1,2} --out "$work/m3" 2>&1) && rc=0 || rc=$?
  check "a folder given twice is refused" contains "$out" "duplicated: case 'typeB-g'"
  # a result that is no case of the file; the temporary file of a killed run is not a result
  echo "x" > "$d/shard-0/other-study.csv"
  echo "x" > "$d/shard-0/.typeB-Y.csv.123.tmp"
  out=$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,2} --out "$work/m4" 2>&1) && rc=0 || rc=$?
  check "an unknown result is refused" contains "$out" "unknown: $d/shard-0/other-study.csv is no case of $cases"
  rm "$d/shard-0/other-study.csv"
  check "a hidden temporary file is not a result" \
    bash -c '"$0" "$1" "${@:3}" --out "$2" 2>/dev/null' "$tools/wri-merge" "$cases" "$work/m5" "$d"/shard-{0,1,2}
  check "... and is not copied" same_as_single "$work/m5"
  # a repeated id in the cases file
  { cat "$cases"; echo '{"id": "force", "system": "x.json", "force": "1", "freq": "5:80:20"}'; } > "$work/dup.jsonl"
  out=$("$tools/wri-merge" "$work/dup.jsonl" "$d"/shard-{0,1,2} --out "$work/m6" 2>&1) && rc=0 || rc=$?
  check "a repeated id in the cases file is refused" contains "$out" \
    "$work/dup.jsonl:9: id 'force' is also the id of line 7; ids must be unique"
  # an existing non-empty --out is kept unless --force
  out=$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,2} --out "$work/m5" 2>&1) && rc=0 || rc=$?
  check "a non-empty --out is refused" contains "$out" "--out $work/m5: exists and is not empty"
  check "... and --force replaces it" \
    bash -c '"$0" "$1" "${@:3}" --out "$2" --force 2>/dev/null' "$tools/wri-merge" "$cases" "$work/m5" \
    "$d"/shard-{0,1,2}
  # one CSV: every row with its case, in the file's order (cases with the same columns: iterative,
  # base displacement); cases with other columns refused
  grep -E '"(bilinear-Y|typeB-Y|typeB-table)"' "$cases" > "$work/same-columns.jsonl"
  local k f
  for k in single n3/shard-0 n3/shard-1 n3/shard-2; do
    mkdir -p "$work/same/$k"
    for f in bilinear-Y typeB-Y typeB-table; do
      [[ ! -f $work/$k/$f.csv ]] || cp "$work/$k/$f.csv" "$work/same/$k/"
    done
  done
  "$tools/wri-merge" "$work/same-columns.jsonl" "$work/same/single" --out "$work/m7" --csv "$work/single.csv" \
    2>/dev/null
  "$tools/wri-merge" "$work/same-columns.jsonl" "$work"/same/n3/shard-{0,1,2} --out "$work/m8" \
    --csv "$work/sharded.csv" 2>/dev/null
  check "--csv of the shards equals --csv of the single run" cmp -s "$work/single.csv" "$work/sharded.csv"
  check "--csv has every row of every case" test "$(wc -l < "$work/single.csv")" = \
    "$(( $(cat "$work"/single/{bilinear-Y,typeB-Y,typeB-table}.csv | wc -l) - 3 + 1 ))"
  out=$("$tools/wri-merge" "$cases" "$d"/shard-{0,1,2} --out "$work/m9" --csv "$work/mixed.csv" 2>&1) && rc=0 || rc=$?
  check "--csv of cases with other columns is refused" contains "$out" "has another header than"
  check "... and writes neither" test ! -e "$work/m9" -a ! -e "$work/mixed.csv"
}

test_parallel() {
  local pdir=""
  # GNU parallel is optional (not in .ci/deps): without it, or with WRI_TEST_STUB_PARALLEL=1
  # (test_cluster_parallel_stub), the stub runs the same script logic.
  if [[ -z ${WRI_TEST_STUB_PARALLEL:-} ]] && type -P parallel > /dev/null &&
     parallel --version 2> /dev/null | grep -q "GNU parallel"; then
    echo "GNU parallel: $(type -P parallel)"
  else
    pdir=$here/stub-parallel
    echo "tests/cluster/stub-parallel stands in for GNU parallel (apt-get install parallel for the real one)"
  fi
  local p=$work/par env=(env "PATH=${pdir:+$pdir:}$PATH" WRI="$here/flaky-wri" WRI_REAL="$wri" FLAKY_SHARD=2
                         FLAKY_MARKER="$work/par-marker")
  # first run: shard 2 fails; nothing merged; the job log says which
  out=$("${env[@]}" "$tools/wri-parallel" "$cases" "$p" 3 2 2>&1) && rc=0 || rc=$?
  check "wri-parallel: a failed shard fails the run (exit 1)" test "$rc" = 1
  check "... says so" contains "$out" "1 shard(s) failed"
  check "... and merges nothing" test ! -e "$p/merged"
  check "... the job log records the failure" awk -F'\t' '$1 == 3 && $7 == 1 {found = 1} END {exit !found}' \
    "$p/parallel.joblog"
  touch -d '2000-01-01' "$p"/shard-0/*.csv
  # the same command again: only shard 2 runs; the others' results are not rewritten
  out=$("${env[@]}" "$tools/wri-parallel" "$cases" "$p" 3 2 2>&1) && rc=0 || rc=$?
  check "wri-parallel: the rerun succeeds" test "$rc" = 0
  check "... running only the failed shard" bash -c '! grep -q "shard 0/3\|shard 1/3" <<< "$0"' "$out"
  check "... shard 0's results untouched" test -z "$(find "$p/shard-0" -name '*.csv' -newer "$cases")"
  check "wri-parallel: merged equals the single run byte for byte" same_as_single "$p/merged"
  out=$("${env[@]}" "$tools/wri-parallel" "$cases" "$p" 4 2>&1) && rc=0 || rc=$?
  check "wri-parallel: another N on the same folder is refused" contains "$out" "was run with N = 3 shards, not 4"
}

test_slurm() {
  local s=$work/slurm st=$work/slurm-state
  local env=(env "PATH=$here/stub-slurm:$PATH" STUB_SLURM_DIR="$st" WRI="$here/flaky-wri" WRI_REAL="$wri"
             FLAKY_SHARD=1 FLAKY_MARKER="$work/slurm-marker")
  out=$("${env[@]}" "$tools/wri-slurm" submit "$cases" "$s" 3 --time=00:05:00 2>&1)
  check "wri-slurm submit: an array of 3 tasks and a merge job after it" contains "$out" \
    "submitted job array 1000 (shards 0-2 of N = 3) and merge job 1001"
  check "... submitted as sbatch --array=0-2, then afterok:1000" test "$(cat "$st/submissions.log")" = \
    "1000 array=0-2 dependency=none script=wri-array-task.sbatch
1001 array=none dependency=afterok:1000 script=wri-merge.sbatch"
  check "... each task ran its shard I/3 (SLURM_ARRAY_TASK_COUNT = 3)" \
    grep -q "shard 0/3 .* 3 task(s) in this submission" "$s/logs/shard-0.1000.out"
  check "... task 1 failed" grep -qx "1 1" "$st/jobs/1000"
  check "... so the merge job never ran" grep -q DependencyNeverSatisfied "$st/jobs/1001"
  check "... and nothing is merged" test ! -e "$s/merged"
  check "wri-slurm status: shard 1 lacks cases" test "$("${env[@]}" "$tools/wri-slurm" status "$s")" = 1
  out=$("${env[@]}" "$tools/wri-slurm" merge "$s" 2>&1) && rc=0 || rc=$?
  check "wri-slurm merge by hand now is refused, naming the missing cases" contains "$out" \
    "missing: case 'typeB-g' ($cases:2) (shard 1/3)"
  touch -d '2000-01-01' "$s"/shard-0/*.csv
  out=$("${env[@]}" "$tools/wri-slurm" resubmit "$s" 2>&1)
  check "wri-slurm resubmit: only shard 1, and a new merge job" contains "$out" \
    "submitted job array 1002 (shards 1 of N = 3) and merge job 1003"
  check "... the resubmitted task still runs shard 1/3 (one task in this submission)" \
    grep -q "shard 1/3 .* 1 task(s) in this submission" "$s/logs/shard-1.1002.out"
  check "... shard 0's results untouched" test -z "$(find "$s/shard-0" -name '*.csv' -newer "$cases")"
  check "... the merge job ran" grep -qx -- "- 0" "$st/jobs/1003"
  check "wri-slurm: merged equals the single run byte for byte" same_as_single "$s/merged"
  out=$("${env[@]}" "$tools/wri-slurm" resubmit "$s" 2>&1)
  check "wri-slurm resubmit with every case present merges without submitting" contains "$out" \
    "every case of $cases has its result; merging"
  out=$("${env[@]}" "$tools/wri-slurm" submit "$cases" "$s" 3 2>&1) && rc=0 || rc=$?
  check "wri-slurm submit into a study folder again is refused" contains "$out" "already holds a study"
}

# A real single-node Slurm started here (as root; Debian's slurmctld, slurmd and munge): its own
# munged, controller and node daemon on free ports, configuration and state in the scratch folder,
# stopped at the end. Exit 77 (ctest: skipped) without root or without the programs.
daemons=()
stop_daemons() {
  local p
  for p in "${daemons[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${daemons[@]}"; do while kill -0 "$p" 2> /dev/null; do sleep 0.2; done; done
  rm -rf "$work"
}
wait_for() {  # wait_for SECONDS COMMAND...: until the command succeeds
  local end=$((SECONDS + $1))
  shift
  until "$@"; do ((SECONDS < end)) || return 1; sleep 0.5; done
}
queue_empty() { [[ -z $(squeue -h -o %i 2> /dev/null) ]]; }
test_slurm_real() {
  local p
  for p in munged slurmctld slurmd sbatch squeue sinfo; do
    type -P "$p" > /dev/null ||
      { echo "skipped: $p is not installed (apt-get install slurmctld slurmd slurm-client munge)"; exit 77; }
  done
  ((EUID == 0)) || { echo "skipped: starting munged and slurmd needs root"; exit 77; }
  trap stop_daemons EXIT
  local d=$work/slurm-real host port
  host=$(hostname -s)
  port=$((20000 + RANDOM % 20000))
  mkdir -p "$d/state" "$d/spool"
  chmod 700 "$d"
  head -c 1024 /dev/urandom > "$d/munge.key"
  chmod 400 "$d/munge.key"
  munged --force --socket="$d/munge.sock" --key-file="$d/munge.key" --pid-file="$d/munged.pid" \
    --log-file="$d/munged.log" --seed-file="$d/munged.seed"
  daemons+=("$(cat "$d/munged.pid")")
  cat > "$d/slurm.conf" <<EOF
ClusterName=writest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge.sock
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=wri Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF=$d/slurm.conf
  slurmctld -D -i -f "$SLURM_CONF" > "$d/slurmctld.out" 2>&1 &
  daemons+=($!)
  slurmd -D -f "$SLURM_CONF" > "$d/slurmd.out" 2>&1 &
  daemons+=($!)
  wait_for 60 bash -c 'sinfo -h -o %t 2> /dev/null | grep -qx idle' ||
    { echo "FAILED: the single-node Slurm did not come up:" >&2; tail -5 "$d"/slurm*.log >&2; exit 1; }
  echo "$(sinfo -V) up on $host (port $port) after $SECONDS s"
  local s=$work/study-real
  local env=(env WRI="$here/flaky-wri" WRI_REAL="$wri" FLAKY_SHARD=1 FLAKY_MARKER="$work/real-marker")
  out=$("${env[@]}" "$tools/wri-slurm" submit "$cases" "$s" 3 2>&1)
  check "real Slurm: submitted an array and a merge job" contains "$out" "(shards 0-2 of N = 3) and merge job"
  wait_for 120 queue_empty || { echo "FAILED: the jobs did not finish" >&2; squeue >&2; exit 1; }
  check "real Slurm: task 1 failed, so nothing is merged" test ! -e "$s/merged"
  check "real Slurm: status names shard 1" test "$("$tools/wri-slurm" status "$s")" = 1
  check "real Slurm: each task ran its shard I/3 from Slurm's copy of the job script" \
    grep -q "shard 0/3 .* 3 task(s) in this submission" "$s"/logs/shard-0.*.out
  out=$("${env[@]}" "$tools/wri-slurm" resubmit "$s" 2>&1)
  check "real Slurm: resubmit submits only shard 1" contains "$out" "(shards 1 of N = 3) and merge job"
  wait_for 120 queue_empty || { echo "FAILED: the resubmitted jobs did not finish" >&2; squeue >&2; exit 1; }
  check "real Slurm: the resubmitted task ran shard 1/3 as the only task" \
    grep -q "shard 1/3 .* 1 task(s) in this submission" "$(ls -t "$s"/logs/shard-1.*.out | head -1)"
  check "real Slurm: merged equals the single run byte for byte" same_as_single "$s/merged"
  echo "real Slurm: $SECONDS s in all"
}

case ${1:-} in
  merge) test_merge ;;
  parallel) test_parallel ;;
  slurm) test_slurm ;;
  slurm-real) test_slurm_real ;;
  *) echo "usage: test_cluster.sh merge|parallel|slurm|slurm-real" >&2; exit 2 ;;
esac
if ((failures)); then
  echo "$failures check(s) FAILED" >&2
  exit 1
fi
echo "all checks passed"
