#!/usr/bin/env bash
# Every sub-command has its own help page (usage, options, an example; exit
# 0), and --set and --vary take keys by one rule: an entry's full path or a
# unique ending of it in whole components; a refused key is named with the
# closest full entry paths (docs/user_guide.md, "Run a case").
source "$(dirname "$0")/lib/common.bash"

# help_page COMMAND USAGE_START OPTION... : `hybeam COMMAND --help` exits 0
# and prints "Usage: USAGE_START", "Options:", "Example", each OPTION the
# command takes, and no other command's usage line; `hybeam help COMMAND`
# prints the same page.
help_page() {
  local command=$1 usage=$2
  shift 2
  local out rc
  out=$("$HYBEAM" "$command" --help 2>&1)
  rc=$?
  n_checked=$((n_checked + 1))
  [[ $rc -eq 0 ]] || fail "$command --help exited $rc: $out"
  for want in "Usage: $usage" "Options:" "Example" "$@"; do
    [[ "$out" == *"$want"* ]] || fail "$command --help lacks '$want': $out"
  done
  for other in run check material ballistic-limit sweep compare; do
    [[ "$other" == "$command" ]] && continue
    [[ "$out" != *"Usage: hybeam $other "* && "$out" != *"  hybeam $other CASE.prm"* ]] ||
      fail "$command --help shows the usage of $other (the global page?)"
  done
  local again
  again=$("$HYBEAM" help "$command" 2>&1)
  [[ "$again" == "$out" ]] || fail "hybeam help $command differs from $command --help"
}

help_page run "hybeam [run] CASE.prm" --output --set --overwrite --restart --quiet --timings
help_page check "hybeam check CASE.prm" --set
help_page material "hybeam material CASE.prm" --path --rate --to --steps --stress-state --output --set
help_page ballistic-limit "hybeam ballistic-limit CASE.prm" --min --max --tol --criterion --jobs \
  --output --set --rerun
help_page sweep "hybeam sweep CASE.prm" --vary --ballistic-limit --min --max --tol --criterion \
  --jobs --output --set --rerun
help_page compare "hybeam compare CASE.prm" --modes --jobs --output --set --rerun
expect 0 "Usage: hybeam --print-parameters FILE.prm" -- "$HYBEAM" --print-parameters --help
# --help anywhere after the command; the global page still lists them all.
expect 0 "Usage: hybeam sweep CASE.prm" -- "$HYBEAM" sweep CASE.prm --vary x=1 --help
expect 0 "hybeam compare CASE.prm" -- "$HYBEAM" --help
expect 2 "there is no command 'frobnicate'" -- "$HYBEAM" help frobnicate
# An unknown option points at the command's page.
expect 2 "See hybeam sweep --help" -- "$HYBEAM" sweep CASE.prm --speed 5

# The examples of each page are valid commands: each names a case file of
# the source tree that hybeam check accepts (a case in cases/).
for command in run check ballistic-limit sweep compare; do
  for f in $("$HYBEAM" "$command" --help | grep -o 'cases/[a-z_]*/[a-z_]*\.prm' | sort -u); do
    expect 0 ": ok" -- "$HYBEAM" check "$SRC/$f"
  done
done

# The key rule, the same for --set and --vary.
case_file="$SRC/tests/studies/small_notched_beam.prm"
tiny=(--set "run/end time=2e-6" --set "run/output interval=1e-6")
# A unique ending is accepted by both and reaches the case.
expect 0 "" -- "$HYBEAM" "$case_file" --output set_short --quiet "${tiny[@]}" --set notch/depth=0.0015
grep -Eq '^ *set depth += 0.0015' set_short/small_notched_beam/used_parameters.prm ||
  fail "--set notch/depth=0.0015 is not in used_parameters.prm"
expect 0 "" -- "$HYBEAM" "$case_file" --output set_full --quiet "${tiny[@]}" --set geometry/notch/depth=0.0015
cmp -s <(grep -v '^#' set_short/small_notched_beam/used_parameters.prm) \
       <(grep -v '^#' set_full/small_notched_beam/used_parameters.prm) ||
  fail "--set notch/depth and --set geometry/notch/depth give different used_parameters.prm"
# (A run this short ends before its impact does: the sweep continues it up
# to its maximum end time, writes its table and then says so, exit 2.)
expect 2 "raise --max-end-time" -- "$HYBEAM" sweep "$case_file" --output vary_short --jobs 1 \
  "${tiny[@]}" --vary notch/depth=0.0015
grep -Eq '^ *set depth += 0.0015' vary_short/small_notched_beam-sweep/depth=0.0015/used_parameters.prm ||
  fail "--vary notch/depth=0.0015 is not in the point's used_parameters.prm"
# A study's --set takes a short key too.
expect 2 "raise --max-end-time" -- "$HYBEAM" sweep "$case_file" --output study_set --jobs 1 \
  "${tiny[@]}" --set notch/width=0.0015 --vary notch/depth=0.0015
grep -Eq '^ *set width += 0.0015' study_set/small_notched_beam-sweep/depth=0.0015/used_parameters.prm ||
  fail "a study's --set notch/width=0.0015 is not in the point's used_parameters.prm"

# Refused keys: the message names the key and the closest full entry
# paths, and the list is the same for --set and --vary.
set_msg=$("$HYBEAM" check "$case_file" --set notch/dpth=0.002 2>&1)
vary_msg=$("$HYBEAM" sweep "$case_file" --output refused --vary notch/dpth=0.002 2>&1)
for m in "$set_msg" "$vary_msg"; do
  n_checked=$((n_checked + 1))
  [[ "$m" == *"no case parameter 'notch/dpth'"* && "$m" == *"closest are geometry/notch/depth"* ]] ||
    fail "unknown key: the message does not name 'notch/dpth' and geometry/notch/depth first: $m"
done
[[ "${set_msg#*closest are }" == "${vary_msg#*closest are }" ]] ||
  fail "--set and --vary list different closest paths: '$set_msg' / '$vary_msg'"
expect 2 "'width' is ambiguous; it may be geometry/notch/width, striker/width" -- \
  "$HYBEAM" check "$case_file" --set width=0.001
expect 2 "'width' is ambiguous; it may be geometry/notch/width, striker/width" -- \
  "$HYBEAM" sweep "$case_file" --output refused --vary width=0.001,0.002
# A part of a component is no ending ("otch/depth" is not "notch/depth").
expect 2 "no case parameter 'otch/depth'" -- "$HYBEAM" check "$case_file" --set otch/depth=0.002
expect 2 "no case parameter 'otch/depth'" -- "$HYBEAM" sweep "$case_file" --output refused --vary otch/depth=0.002
expect 2 "no case parameter 'nowhere/x'" -- "$HYBEAM" check "$case_file" --set nowhere/x=1
[[ ! -e refused ]] || fail "a refused sweep left the folder 'refused'"
finish
