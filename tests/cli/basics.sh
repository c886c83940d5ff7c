#!/usr/bin/env bash
# The hybeam command's basics: help, version, print-parameters round trip,
# --set overrides, unknown entries and files.
source "$(dirname "$0")/lib/common.bash"

expect 0 "Usage:" -- "$HYBEAM" --help
for c in check ballistic-limit sweep compare; do
  expect 0 "Usage: hybeam $c CASE.prm" -- "$HYBEAM" $c --help
done
expect 0 "hybeam ${HYBEAM_VERSION:-0.}" -- "$HYBEAM" --version
expect 0 "deal.II 9." -- "$HYBEAM" --version
expect 2 "no arguments" -- "$HYBEAM"
expect 2 "unknown option '--bogus'" -- "$HYBEAM" --bogus

# print-parameters: the printed file parses back, and the parameters it
# gives print the same file again (a round trip through .prm and .json).
for ext in prm json; do
  expect 0 "wrote every parameter" -- "$HYBEAM" --print-parameters "defaults.$ext"
  grep -q "end time" "defaults.$ext" || fail "defaults.$ext lacks 'end time'"
  grep -q "\[s\]" "defaults.$ext" || fail "defaults.$ext lacks units in the documentation"
  expect 0 ": ok" -- "$HYBEAM" check "defaults.$ext"
done
"$HYBEAM" --print-parameters defaults2.prm > /dev/null
cmp -s defaults.prm defaults2.prm || fail "--print-parameters is not deterministic"
# used_parameters.prm of a run reproduces itself when run again
"$HYBEAM" run defaults.prm --output rt1 --quiet --set "run/end time=2e-6" --set "run/output interval=1e-6" \
  > /dev/null 2>&1 || fail "running the printed defaults failed"
"$HYBEAM" run rt1/defaults/used_parameters.prm --output rt2 --quiet > /dev/null 2>&1 \
  || fail "running used_parameters.prm failed"
grep -v '^#' rt1/defaults/used_parameters.prm > used1.txt
grep -v '^#' rt2/used_parameters/used_parameters.prm > used2.txt
diff -q used1.txt used2.txt > /dev/null || fail "used_parameters.prm does not reproduce itself: $(diff used1.txt used2.txt | head)"
expect 2 "must end in .prm or .json" -- "$HYBEAM" --print-parameters defaults.txt

# A case with an unknown entry names file, line and entry.
printf 'subsection run\n  set end time = 2e-3\n  set bogus entry = 1\nend\n' > unknown.prm
expect 2 "unknown.prm" -- "$HYBEAM" unknown.prm
expect 2 "bogus entry" -- "$HYBEAM" unknown.prm
expect 2 "Line <3>" -- "$HYBEAM" unknown.prm

# A malformed value names the entry and the value.
printf 'subsection run\n  set end time = soon\nend\n' > malformed.prm
expect 2 "soon" -- "$HYBEAM" malformed.prm
expect 2 "end time" -- "$HYBEAM" malformed.prm

# Missing file.
expect 2 "cannot read the case file 'missing.prm'" -- "$HYBEAM" missing.prm

# --set reaches used_parameters.prm; original.prm is the input verbatim.
printf '# my case\nset mode = fem\nsubsection run\n  set output interval = 1e-6\nend\n' > small.prm
expect 0 "" -- "$HYBEAM" small.prm --output out --quiet --set "run/end time=2.5e-6" --set "run/output interval=1e-6" --set "geometry/span=0.2"
grep -Eq "^ *set end time += 2.5e-6" out/small/used_parameters.prm || fail "--set run/end time not in used_parameters.prm"
grep -Eq "^ *set span += 0.2( |$)" out/small/used_parameters.prm || fail "--set geometry/span not in used_parameters.prm"
cmp -s small.prm out/small/original.prm || fail "original.prm differs from the input"
[[ -s out/small/log.txt ]] || fail "log.txt is empty"
expect 2 "no case parameter 'nowhere/x'" -- "$HYBEAM" small.prm --output out2 --set nowhere/x=1
expect 2 "no case parameter 'run/x'" -- "$HYBEAM" small.prm --output out2 --set run/x=1
expect 2 "banana" -- "$HYBEAM" small.prm --output out2 --set mode=banana
expect 2 "not of the form" -- "$HYBEAM" small.prm --output out2 --set mode

# A run folder with results is kept unless --overwrite; other files survive.
echo keep > out/small/my_notes.txt
expect 2 "already holds results" -- "$HYBEAM" small.prm --output out --quiet
expect 0 "" -- "$HYBEAM" small.prm --output out --quiet --overwrite
[[ -f out/small/my_notes.txt ]] || fail "--overwrite deleted a file HyBeam does not write"

finish
