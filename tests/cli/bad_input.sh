#!/usr/bin/env bash
# Bad input gets a clear message naming the entry and the value, exit code 2,
# and leaves earlier results intact. Each case: exit code and a
# substring of the message.
source "$(dirname "$0")/lib/common.bash"

# A small valid case, then mutations of it.
cat > good.prm <<'PRM'
set mode = fem
subsection run
  set end time = 2e-6
  set output interval = 1e-6
end
subsection geometry
  set span = 0.16
  set thickness = 0.008
  subsection notch
    set shape = rectangular
    set depth = 0.002
    set width = 0.001
  end
end
subsection material
  set preset = mild-steel
end
subsection fem
  set elements through thickness = 2
end
PRM
expect 0 "" -- "$HYBEAM" good.prm --output out --quiet
cp out/good/history.csv history_before.csv

# bad <exit code> <substring> <sed expression or 'raw:'text> [hybeam options...]
n=0
bad() {
  local code=$1 substring=$2 edit=$3
  shift 3
  n=$((n + 1))
  local f="bad_$n.prm"
  if [[ "$edit" == raw:* ]]; then printf '%b' "${edit#raw:}" > "$f"; else sed -e "$edit" good.prm > "$f"; fi
  expect "$code" "$substring" -- "$HYBEAM" "$f" --output out --quiet --overwrite "$@"
  # the message names the file for problems inside it
}

bad 2 "No entry with name <bogus>" 's/set end time = 2e-6/set end time = 2e-6\n  set bogus = 1/'
bad 2 "run/end time = soon is not a number; allowed: a number of at least 0" 's/set end time = 2e-6/set end time = soon/'
bad 2 "end time" 's/set end time = 2e-6/set end time = -1/'
bad 2 "banana" 's/set mode = fem/set mode = banana/'
bad 2 "geometry/thickness = 0 is not allowed" 's/set thickness = 0.008/set thickness = 0/'
bad 2 "span" 's/set span = 0.16/set span = -0.16/'
bad 2 "geometry/notch/depth = 0.009" 's/set depth = 0.002/set depth = 0.009/'
bad 2 "outside the free span" 's/set width = 0.001/set width = 0.001\n    set position = 0.0799/'
bad 2 "clamp length = 0.2" 's/set span = 0.16/set span = 0.16\n  set clamp length = 0.2/'
bad 2 "time step safety factor" 's/set end time = 2e-6/set end time = 2e-6\n  set time step safety factor = 2/'
bad 2 "unobtainium" 's/set preset = mild-steel/set preset = unobtainium/'
bad 2 "Young's modulus" 's/set preset = mild-steel/set preset = mild-steel\n  set Young'"'"'s modulus = -5/'
bad 2 "Poisson" 's/set preset = mild-steel/set preset = mild-steel\n  set Poisson'"'"'s ratio = 0.5/'
bad 2 "density" 's/set preset = mild-steel/set preset = mild-steel\n  set density = 0/'
bad 2 "striker/mass = 0" 's/set mode = fem/set mode = fem\nsubsection striker\n  set mass = 0\nend/'
bad 2 "striker/corner radius" 's/set mode = fem/set mode = fem\nsubsection striker\n  set nose = flat\n  set width = 0.002\n  set corner radius = 0.002\nend/'
bad 2 "striker/position = 0.5" 's/set mode = fem/set mode = fem\nsubsection striker\n  set position = 0.5\nend/'
bad 2 "geometry/notch/root radius = 0.0006 m does not fit a v notch 0.001 m wide and 0.002 m deep; allowed: 0 <= root radius < 0.0005 m" 's/set shape = rectangular/set shape = v\n    set root radius = 0.0006/'
bad 2 "geometry/notch/root radius = 0.0006 m does not fit a u notch 0.001 m wide and 0.002 m deep; allowed: 0 <= root radius <= 0.0005 m" 's/set shape = rectangular/set shape = u\n    set root radius = 0.0006/'
bad 2 "root radius must be >= 0 (found -0.0001)" 's/set thickness = 0.008/set thickness = 0.008\n  set additional notches = u bottom 0.04 0.001 0.001 -0.0001/'
bad 2 "geometry/kind = rod takes no notches (geometry/notch/shape = rectangular); allowed: shape = none" 's/set thickness = 0.008/set thickness = 0.008\n  set kind = rod/'
bad 2 "geometry/kind = rod needs dimension = 3 (found dimension = 2)" 's/set shape = rectangular/set shape = none/; s/set thickness = 0.008/set thickness = 0.008\n  set kind = rod/'
bad 2 "expected 5 or 6 words" 's/set thickness = 0.008/set thickness = 0.008\n  set additional notches = v bottom 0.04/'
bad 2 "shape = 'round'" 's/set thickness = 0.008/set thickness = 0.008\n  set additional notches = round bottom 0.04 0.001 0.001/'
bad 2 "only allowed for a plate" 's/set thickness = 0.008/set thickness = 0.008\n  set additional notches = v left 0.0 0.001 0.001/'
bad 2 "velocity patch/enabled = true is only allowed" 's/set thickness = 0.008/set thickness = 0.008\n  subsection velocity patch\n    set enabled = true\n    set to = 0.001\n  end/'
bad 2 "is not a point" 's/set mode = fem/set mode = fem\nsubsection output\n  set probes = 0.1\nend/'
bad 2 "is not inside the body" 's/set mode = fem/set mode = fem\nsubsection output\n  set probes = 5, 5\nend/'
bad 2 "checks/energy error stop" 's/set mode = fem/set mode = fem\nsubsection checks\n  set energy error stop = 0.01\nend/'
bad 2 "degree" 's/set elements through thickness = 2/set elements through thickness = 2\n  set degree = 7/'
bad 2 "is available in 2D only, and dimension = 3" 's/set mode = fem/set mode = fem\nset dimension = 3/; s/set elements through thickness = 2/set elements through thickness = 2\n  set degree = 1\n  set quadrature = reduced/'
bad 2 "hourglass stiffness" 's/set elements through thickness = 2/set elements through thickness = 2\n  set hourglass stiffness = -1/'
bad 2 "fem/fine element size" 's/set elements through thickness = 2/set elements through thickness = 2\n  set fine element size = 0.05/'
bad 2 "at most 1e6 along the beam" 's/set span = 0.16/set span = 99999999999/'
bad 2 "plain folder name" 's/set end time = 2e-6/set end time = 2e-6\n  set name = a\/b/'
bad 2 "unequal numbers of 'subsection' and 'end'" 'raw:set mode = fem\nsubsection run\nset end time = 1\n'
bad 2 "Invalid format of 'set'" 'raw:set mode\n'

# options and files
expect 2 "cannot read the case file 'nothere.prm'" -- "$HYBEAM" nothere.prm
mkdir -p adir.prm
expect 2 "'adir.prm' is not a regular file" -- "$HYBEAM" adir.prm --output out --quiet
expect 2 "no case parameter 'nowhere/x'" -- "$HYBEAM" good.prm --output out --quiet --overwrite --set nowhere/x=1
expect 2 "no case parameter 'run/x'; the closest are" -- "$HYBEAM" good.prm --output out --quiet --overwrite --set run/x=1
expect 2 "not of the form section/entry=value" -- "$HYBEAM" good.prm --output out --quiet --overwrite --set run
expect 2 "geometry/span = wide is not a number" -- "$HYBEAM" good.prm --output out --quiet --overwrite --set "geometry/span=wide"
expect 2 "unknown option '--frobnicate'" -- "$HYBEAM" good.prm --frobnicate
expect 2 "exactly one case file" -- "$HYBEAM" run good.prm good.prm
expect 2 "needs a value" -- "$HYBEAM" good.prm --output
echo "not a folder" > plainfile
expect 2 "cannot create the output folder" -- "$HYBEAM" good.prm --output plainfile --quiet
expect 2 "already holds results" -- "$HYBEAM" good.prm --output out --quiet
printf '{ "mode": "fem", "nonsense": "1" }' > bad.json
expect 2 "nonsense" -- "$HYBEAM" bad.json --output out --quiet --overwrite

# Earlier results are intact after all these refused runs.
cmp -s history_before.csv out/good/history.csv || fail "the earlier history.csv was changed by a refused run"
[[ -f out/good/solution.pvd ]] || fail "the earlier solution.pvd was removed by a refused run"
echo "$n mutated case files, $n_checked checks"
finish
