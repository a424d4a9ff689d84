#!/bin/bash
# Faults in a run through the apps, one per call:
#   app_faults.sh <fault> <app> <work dir> [arguments of the fault]
# with MPIRUN="mpiexec -n" for the 2-rank faults. Each prints FAIL and the app's output on a failure.
set -u
fault=$1 app=$2 work=$3
shift 3
rm -rf "$work" && mkdir -p "$work"
log=$work/run.log
fail() {
  echo "FAIL: $*"
  [ -f "$log" ] && cat "$log"
  exit 1
}
# Runs the app (under a launcher for 2 ranks) with a 300 s limit: a hang is a failure, not a stall.
run() { timeout 300 "$@" >"$log" 2>&1; }
expect_failure() {
  local status=$1
  [ "$status" -ne 0 ] || fail "the run succeeded; it should have failed"
  [ "$status" -ne 124 ] || fail "the run hung (killed after 300 s)"
}
expect() { grep -qE -- "$1" "$log" || fail "the output lacks '$1'"; }
truncate_half() { truncate -s $(($(stat -c %s "$1") / 2)) "$1"; }

case $fault in
flow-divergence)
  # <case>: diverges; the message names step, time, field, coordinates and the last good checkpoint,
  # nothing of the failed step looks complete, and a run continued from that checkpoint diverges at
  # the same step with the same message (the checkpoint is the uninterrupted run's state).
  case_file=$1
  run "$app" "$case_file" --output-dir "$work/out"
  expect_failure $?
  expect "error: the flow diverged at step [0-9]+ \(t = [0-9.e+-]+ s\): field (velocity|pressure)"
  expect "at the node at \([-0-9.e+]+, [-0-9.e+]+, [-0-9.e+]+\) m"
  expect "the last good checkpoint is $work/out/checkpoint \(step [0-9]+\)"
  good=$(sed -n 's/.*last good checkpoint is .* (step \([0-9]*\)).*/\1/p' "$log")
  message=$(sed -n 's/.*\(the flow diverged at step[^;]*\);.*/\1/p' "$log" | head -1)
  [ -n "$message" ] || fail "no divergence message"
  [ -s "$work/out/checkpoint.0of1" ] || fail "no checkpoint left"
  [ -e "$work/out/history.csv" ] && fail "history.csv of a failed run looks complete"
  [ -s "$work/out/history.csv.partial" ] || fail "the history of the failed run is not kept as history.csv.partial"
  cp "$log" "$work/first.log"
  run "$app" "$case_file" --output-dir "$work/again" --restart "$work/out/checkpoint"
  expect_failure $?
  expect "restarted at step $good"
  grep -qF -- "$message" "$log" || fail "the continued run does not fail as the first did: '$message'"
  ;;
rank-error)
  # <case> <checkpoint dir of a 2-rank run>: rank 1's checkpoint file is truncated; rank 1 fails, every
  # rank stops (no hang) and the message is rank 1's, naming its file.
  case_file=$1 from=$2
  cp "$from"/checkpoint.0of2 "$from"/checkpoint.1of2 "$work/" || fail "no 2-rank checkpoint in $from"
  truncate_half "$work/checkpoint.1of2"
  # shellcheck disable=SC2086  # MPIRUN is a command and its arguments
  run $MPIRUN 2 "$app" "$case_file" --restart "$work/checkpoint" --output-dir "$work/out"
  expect_failure $?
  expect "\[rank 1\] error: .*checkpoint\.1of2: checkpoint is truncated"
  grep -q "\[rank 0\] error" "$log" && fail "rank 0 reports an error of its own"
  ;;
crosswind-rank-error)
  # <case>: a 2-rank coupled run writes its checkpoints; rank 1's is cut short, and the continued run
  # stops on every rank with rank 1's message naming the file.
  case_file=$1
  # shellcheck disable=SC2086
  run $MPIRUN 2 "$app" "$case_file" --output-dir "$work/out" --end-time 0.04 || fail "the first 2-rank run failed"
  [ -s "$work/out/coupled.checkpoint.1of2" ] || fail "no coupled.checkpoint.1of2"
  truncate_half "$work/out/coupled.checkpoint.1of2"
  # shellcheck disable=SC2086
  run $MPIRUN 2 "$app" "$case_file" --output-dir "$work/out" --restart "$work/out/coupled.checkpoint"
  expect_failure $?
  expect "\[rank 1\] error: .*coupled\.checkpoint\.1of2"
  grep -q "\[rank 0\] error" "$log" && fail "rank 0 reports an error of its own"
  ;;
foreign-checkpoint)
  # <case> <restart flag value> <foreign file> <name the message must hold>
  case_file=$1 base=$2 foreign=$3 name=$4
  cp "$foreign" "$work/$name"
  run "$app" "$case_file" --output-dir "$work/out" --restart "$work/$base"
  expect_failure $?
  expect "$name"
  ;;
crosswind-divergence)
  # <case> <precursor checkpoint>: a coupled run at a far too large time step, from a good precursor:
  # the message names step, time, field, node and the precursor checkpoint as the last good state, and
  # no coupled checkpoint or complete-looking coupled.csv is written.
  case_file=$1 precursor=$2
  mkdir -p "$work/out"
  cp "$precursor" "$work/out/" || fail "no precursor checkpoint $precursor"
  run "$app" "$case_file" --output-dir "$work/out"
  expect_failure $?
  expect "precursor: reused"
  expect "error: coupled run: the flow diverged at step [0-9]+ \(t = [0-9.e+-]+ s\): field (velocity|pressure)"
  expect "at the node at \([-0-9.e+]+, [-0-9.e+]+, [-0-9.e+]+\) m"
  expect "the last good checkpoint is $work/out/precursor\.checkpoint\.0of1"
  [ -e "$work/out/coupled.checkpoint.0of1" ] && fail "a coupled checkpoint was written after the divergence"
  [ -e "$work/out/coupled.csv" ] && fail "coupled.csv of a failed run looks complete"
  cmp -s "$precursor" "$work/out/precursor.checkpoint.0of1" || fail "the precursor checkpoint changed"
  ;;
output-not-writable)
  # <app arguments before the output directory option...>: the output directory is a regular file, or
  # lies below one; the message names it and the reason, and the file is left alone.
  echo "a file, not a directory" >"$work/file"
  run "$app" "$@" "$work/file/out"
  expect_failure $?
  expect "$work/file/out: cannot create the output directory: Not a directory"
  run "$app" "$@" "$work/file"
  expect_failure $?
  expect "$work/file: cannot create the output directory"
  [ "$(cat "$work/file")" = "a file, not a directory" ] || fail "the file was changed"
  ;;
disk-full)
  # <case> <directory of an earlier run>: the run goes into a copy of the earlier run's directory with
  # history.csv's partial file on /dev/full (a full disk for that file); the error names history.csv
  # and the earlier history.csv stays as it was.
  case_file=$1 earlier=$2
  [ -e /dev/full ] || { echo "no /dev/full: skipped"; exit 0; }
  cp -r "$earlier" "$work/out" || fail "no earlier run in $earlier"
  rm -f "$work/out"/*.partial
  ln -s /dev/full "$work/out/history.csv.partial"
  run "$app" "$case_file" --steps 20 --output-dir "$work/out"
  expect_failure $?
  expect "$work/out/history\.csv: writing failed \(disk full\?\)"
  cmp -s "$earlier/history.csv" "$work/out/history.csv" || fail "the earlier history.csv was changed"
  ;;
*)
  fail "unknown fault $fault"
  ;;
esac
echo "PASS: $fault"
