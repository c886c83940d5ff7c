#!/usr/bin/env bash
# Limits of case reading and of a run's size (docs/user_guide.md, "Case
# files" and "Limits"): whatever a case holds, reading it ends quickly with
# exit code 2 and a message that names the file (or --set), the entry, the
# value and what is allowed; a case too large for the machine or too long
# to end is refused before any work, and a refused run leaves no run folder.
source "$(dirname "$0")/lib/common.bash"

cat > base.prm <<'PRM'
set mode = fem
subsection run
  set end time = 2e-6
  set output interval = 1e-6
end
subsection geometry
  set span = 0.16
  set thickness = 0.008
end
subsection fem
  set elements through thickness = 2
end
PRM

# Includes that fan out (each of 2000 lines including the next file, three
# levels: 8e9 copies of the last file) stop at the total size limit in
# about a second (1.5 s measured; 60 s allowed for the sanitized build)
# instead of filling the memory for hours.
python3 - <<'PY'
open('fan3.prm', 'w').write('# ' + 'x' * 1000 + '\n')
for level in (2, 1, 0):
    open(f'fan{level}.prm', 'w').write(f'include fan{level + 1}.prm\n' * 2000)
PY
start=$SECONDS
expect 2 "bytes; allowed: at most 4194304 bytes in all" -- "$HYBEAM" check fan0.prm
(( SECONDS - start <= 60 )) || fail "the fan-out include took $((SECONDS - start)) s (allowed 60 s)"
# A symbolic link that points to itself is named as such, not as missing.
ln -s loop.prm loop.prm
printf 'include loop.prm\n' > with_loop.prm
expect 2 "Too many levels of symbolic links" -- "$HYBEAM" check with_loop.prm

# Values in a .prm file and in --set: the message names the line, the full
# path of the entry, the value and the allowed values in words.
sed 's/set span = 0.16/set span = 1e999/' base.prm > huge.prm
expect 2 "line 7 of 'huge.prm': geometry/span = 1e999 is beyond the largest number (1.8e308); allowed: a number of at least 0" \
  -- "$HYBEAM" check huge.prm
sed 's/set end time = 2e-6/set end time = soon/' base.prm > soon.prm
expect 2 "line 3 of 'soon.prm': run/end time = soon is not a number" -- "$HYBEAM" check soon.prm
sed 's/set elements through thickness = 2/set elements through thickness = 2.5/' base.prm > frac.prm
expect 2 "fem/elements through thickness = 2.5 is not a whole number; allowed: a whole number from 1 to 1000" \
  -- "$HYBEAM" check frac.prm
expect 2 "--set 'run/end time=1e999': run/end time = 1e999 is beyond the largest number" \
  -- "$HYBEAM" check base.prm --set "run/end time=1e999"
expect 2 "--set 'breadth=4.9e-324': geometry/breadth = 4.9e-324 is a subnormal number" \
  -- "$HYBEAM" check base.prm --set "breadth=4.9e-324"
expect 2 "run/end time = inf is not a finite number" -- "$HYBEAM" check base.prm --set "run/end time=inf"

# JSON cases: the entry is named for a value of the wrong type, a
# subsection given a value, null, a member given twice, and a top level
# that is not an object.
printf '{"mode": 3}\n' > number_mode.json
expect 2 "mode = 3 is not allowed; allowed: one of hybrid, fem, sph" -- "$HYBEAM" check number_mode.json
printf '{"geometry": {"span": true}}\n' > bool_span.json
expect 2 "geometry/span = true is not a number" -- "$HYBEAM" check bool_span.json
printf '{"geometry": "wide"}\n' > string_section.json
expect 2 "'geometry' is a subsection, but its value is the string 'wide'" -- "$HYBEAM" check string_section.json
printf '{"geometry": {"span": null}}\n' > null_span.json
expect 2 "'geometry/span' is null" -- "$HYBEAM" check null_span.json
printf '{"geometry": {"span": {}}}\n' > object_span.json
expect 2 "'geometry/span' is an entry, but its value is an object" -- "$HYBEAM" check object_span.json
printf '{"mode": "fem", "mode": "sph"}\n' > twice.json
expect 2 "'mode' is given twice" -- "$HYBEAM" check twice.json
printf '"fem"\n' > top_string.json
expect 2 "the top level is the string 'fem'; allowed: an object" -- "$HYBEAM" check top_string.json
printf '{"geometry": {"span": 1e999}}\n' > overflow.json
expect 2 "not valid JSON (in 'geometry/span')" -- "$HYBEAM" check overflow.json
printf '{"geometry": {"spam": 0.2}}\n' > typo.json
expect 2 "no case parameter 'geometry/spam'; the closest are geometry/span" -- "$HYBEAM" check typo.json
# deal.II's own form (what --print-parameters writes) is read as before.
printf '{"mode": "fem", "run": {"end time": {"value": "2e-6"}, "output interval": 1e-6}}\n' > dealii_form.json
expect 0 "time step" -- "$HYBEAM" check dealii_form.json

# A run that would take more than 1e8 steps of the model's own stable
# step is refused by check and by the run, before its run folder exists.
long=(--set "run/end time=1000" --set "run/output interval=1" --set "output/history interval=1")
expect 2 "in case file 'base.prm': run/end time = 1000 s takes about" -- "$HYBEAM" check base.prm "${long[@]}"
expect 2 "allowed: at most 100000000 steps" -- "$HYBEAM" base.prm --output out --quiet "${long[@]}"
[[ ! -e out/base ]] || fail "the refused long run left out/base"
n_checked=$((n_checked + 1))

# check says what memory the case needs and what the run may use.
expect 0 "memory estimate: about 0.2" -- "$HYBEAM" check base.prm
# The address-space limit (ulimit -v) counts: an SPH case of about 3.7 GB
# fits this machine but not a 3 GB limit. (Under AddressSanitizer, whose
# shadow memory needs an unlimited address space, this part is skipped. The
# library list is read whole: with pipefail, `ldd | grep -q` can fail on
# SIGPIPE when grep stops at the first match.)
linked=$(ldd "$HYBEAM" 2> /dev/null)
if [[ $linked != *libasan* ]]; then
  { sed 's/set mode = fem/set mode = sph/' base.prm
    printf 'subsection sph\n  set particle spacing = 5e-5\nend\n'; } > sph_fine.prm
  expect 2 "SPH particles at sph/particle spacing = 5e-05 m" -- bash -c "ulimit -v 3000000 && exec '$HYBEAM' check sph_fine.prm"
  expect 2 "the address-space limit, ulimit -v, less 1 GB" -- bash -c "ulimit -v 3000000 && exec '$HYBEAM' sph_fine.prm --output out --quiet"
fi

# A run name with a control character is refused, and the message shows
# it escaped.
out=$("$HYBEAM" base.prm --output out --quiet --set "run/name=a$(printf '\033')[31mb" 2>&1)
rc=$?
n_checked=$((n_checked + 1))
[[ $rc -eq 2 && "$out" == *"run/name = 'a\\x1b[31mb' holds a control character"* ]] ||
  fail "run/name with an escape: exit $rc, output: $out"
[[ "$out" != *$'\033'* ]] || fail "the run/name message holds a raw escape character"
[[ -z "$(ls out 2> /dev/null)" ]] || fail "the refused runs left folders in out: $(ls out)"

finish
