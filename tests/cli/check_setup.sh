#!/usr/bin/env bash
# `hybeam check` builds the model as a run does before its first step and
# says what it built; what setup refuses, check refuses, and a refused run
# leaves no run folder behind (docs/user_guide.md, "Case files").
source "$(dirname "$0")/lib/common.bash"

case_file="$SRC/cases/notched_beam/notched_beam.prm"
out=$("$HYBEAM" check "$case_file" 2>&1)
rc=$?
n_checked=$((n_checked + 1))
[[ $rc -eq 0 ]] || fail "check of the default case exited $rc: $out"
for what in "FE mesh:" "SPH:" "SPH windows" "time step" "steps to run/end time" \
            "wall time estimate" "notched_beam.prm: ok"; do
  [[ "$out" == *"$what"* ]] || fail "check of the default case does not say '$what': $out"
done

# Too few particle layers through the height (an SPH setup check).
sed 's/set particle spacing *= .*/set particle spacing = 0.006/' "$case_file" > few_layers.prm
grep -q "particle spacing = 0.006" few_layers.prm || fail "few_layers.prm: no particle spacing entry"
expect 2 "fewer than 2 particle layers" -- "$HYBEAM" check few_layers.prm --set mode=sph
expect 2 "fewer than 2 particle layers" -- "$HYBEAM" few_layers.prm --set mode=sph --output out --quiet
[[ ! -e out/few_layers-sph && ! -e out/few_layers ]] || fail "the refused run left out/few_layers-sph"

# The hybrid node-spacing rule (an overlap check of the model), with the
# fem section's element in the segments.
expect 2 "the FE node spacing in the overlap" -- "$HYBEAM" check "$case_file" \
  --set "fem/elements through thickness=1" --set "fem/degree=1" \
  --set "hybrid/far field element=fem section"
expect 2 "the FE node spacing in the overlap" -- "$HYBEAM" "$case_file" --output out --quiet \
  --set "fem/elements through thickness=1" --set "fem/degree=1" \
  --set "hybrid/far field element=fem section"
[[ ! -e out/notched_beam ]] || fail "the refused hybrid run left out/notched_beam"
# With the default one-point Q1 segments the element count is raised to
# keep the node spacing at most 2 dx: H / (2 dx) = 8 mm / 1 mm = 8.
expect 0 "far field of one-point Q1 elements, 8 through the thickness" -- "$HYBEAM" check \
  "$case_file" --set "fem/elements through thickness=1"

# A hybrid striker beyond the clamp end is blamed on the striker position.
expect 2 "striker/position = 0.09 m puts the impact zone outside" -- "$HYBEAM" check "$case_file" \
  --set "striker/position=0.09"
n_checked=$((n_checked + 2))
finish
