#!/usr/bin/env bash
# The default run folder is named after the case file, followed by -<mode>
# when --set mode=... gives another mode than the case file's, so the
# hybrid run of the default case and its FEM-only variant do not collide;
# run/name is taken as it is. A run/end time shorter than run/output
# interval makes the interval the end time, with a note in the log
# (docs/user_guide.md, "The run folder").
source "$(dirname "$0")/lib/common.bash"

hybrid_case="$SRC/cases/notched_beam/notched_beam.prm" # set mode = hybrid
grep -Eq '^set mode *= *hybrid' "$hybrid_case" || fail "$hybrid_case is not a hybrid case"
short=(--set "run/end time=2e-6" --set "run/output interval=1e-6")

expect 0 "" -- "$HYBEAM" "$hybrid_case" --output out --quiet "${short[@]}"
expect 0 "" -- "$HYBEAM" "$hybrid_case" --output out --quiet "${short[@]}" --set mode=fem
[[ -f out/notched_beam/summary.json ]] || fail "the hybrid run is not in out/notched_beam"
[[ -f out/notched_beam-fem/summary.json ]] || fail "the FEM-only run is not in out/notched_beam-fem"
grep -q '"mode": "hybrid"' out/notched_beam/summary.json || fail "out/notched_beam is not the hybrid run"
grep -q '"mode": "fem"' out/notched_beam-fem/summary.json || fail "out/notched_beam-fem is not the FEM-only run"
# The case file's own mode given again is no other mode: the same folder.
expect 2 "already holds results" -- "$HYBEAM" "$hybrid_case" --output out --quiet "${short[@]}" --set mode=hybrid
# run/name is the folder's name whatever the mode.
expect 0 "" -- "$HYBEAM" "$hybrid_case" --output out --quiet "${short[@]}" --set mode=fem --set run/name=mine
[[ -f out/mine/summary.json && ! -e out/mine-fem ]] || fail "run/name=mine did not give out/mine"
# A study's folder follows the same rule.
# (The short run ends before its impact does: the sweep continues it up to
# its maximum end time and then says so, exit 2, with the point in place.)
expect 2 "raise --max-end-time" -- "$HYBEAM" sweep "$hybrid_case" --output study --jobs 1 \
  "${short[@]}" --set mode=fem --vary striker/velocity=10
[[ -f study/notched_beam-fem-sweep/velocity=10/summary.json ]] ||
  fail "the sweep with --set mode=fem is not in study/notched_beam-fem-sweep"

# A shortened end time below the output interval (the case has 2e-5 s):
# the run goes, the log notes the clamp, and the series holds the first and
# the last state only.
grep -Eq 'set output interval *= *0.00002' "$hybrid_case" || fail "the case's output interval is not 2e-5 s"
out=$("$HYBEAM" "$hybrid_case" --output clamp --set mode=fem --set "run/end time=5e-6" 2>&1)
rc=$?
n_checked=$((n_checked + 1))
[[ $rc -eq 0 ]] || fail "a run with end time 5e-6 s below the output interval 2e-5 s exited $rc: $out"
note="note: run/output interval = 2e-05 s is longer than run/end time = 5e-06 s; the output interval is the end time"
[[ "$out" == *"$note"* ]] || fail "the screen lacks the note '$note': $out"
grep -qF "$note" clamp/notched_beam-fem/log.txt || fail "log.txt lacks the note"
n_outputs=$(grep -c 'DataSet' clamp/notched_beam-fem/solution.pvd)
[[ $n_outputs -eq 2 ]] || fail "solution.pvd has $n_outputs outputs, expected 2 (t = 0 and the end)"
last=$(grep -o 'timestep="[^"]*"' clamp/notched_beam-fem/solution.pvd | tail -1 | cut -d'"' -f2)
awk -v t="$last" 'BEGIN { exit !(t > 4.9999e-6 && t < 5.0001e-6) }' ||
  fail "the last output of solution.pvd is at t = $last s, not at the end time 5e-6 s"
expect 0 "$note" -- "$HYBEAM" check "$hybrid_case" --set "run/end time=5e-6"
# An interval within the end time gets no note.
out=$("$HYBEAM" check "$hybrid_case" 2>&1)
[[ "$out" != *"note: run/output interval"* ]] || fail "check notes a clamp the case does not need: $out"
finish
