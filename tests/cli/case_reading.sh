#!/usr/bin/env bash
# Case reading cannot crash, hang or run out of memory, whatever the case
# file holds: every problem is exit code 2 with a message that names the
# file and what is allowed (docs/user_guide.md, "Case files"). Includes are
# read relative to the including file and recorded in original.prm.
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

# Includes: a file that includes itself, two that include each other, a
# chain deeper than the limit, a named pipe and a device behind .prm names
# (which would hang or never end), a file that is not a .prm file.
printf 'include self.prm\n' > self.prm
expect 2 "includes itself" -- "$HYBEAM" check self.prm
printf 'include b.prm\n' > a.prm
printf 'include a.prm\n' > b.prm
expect 2 "includes itself" -- "$HYBEAM" check a.prm
for i in $(seq 0 10); do printf 'include deep%d.prm\n' $((i + 1)) > deep$i.prm; done
printf '\n' > deep11.prm
expect 2 "deep; allowed: at most 8" -- "$HYBEAM" check deep0.prm
mkfifo pipe.prm
printf 'include pipe.prm\n' > with_pipe.prm
expect 2 "is not a regular file (it is a named pipe); allowed: a regular file" -- "$HYBEAM" check with_pipe.prm
expect 2 "is a named pipe" -- "$HYBEAM" with_pipe.prm --output out --quiet
ln -s /dev/zero zero.prm
printf 'include zero.prm\n' > with_zero.prm
expect 2 "(it is a character device)" -- "$HYBEAM" check with_zero.prm
printf 'include /etc/hostname\n' > with_etc.prm
expect 2 "only .prm case files can be included" -- "$HYBEAM" check with_etc.prm
expect 2 "is a named pipe" -- "$HYBEAM" check pipe.prm
head -c 2000000 /dev/zero | tr '\0' '#' > big.prm
expect 2 "bytes; allowed: at most 1048576" -- "$HYBEAM" check big.prm

# A working include, read relative to the including file (not the current
# folder), with its line numbers in messages and its text in original.prm.
mkdir -p cases/parts
cp base.prm cases/parts/base.prm
printf 'include parts/base.prm\nsubsection run\n  set end time = 1e-6\nend\n' > cases/top.prm
mkdir -p elsewhere
(cd elsewhere && expect 0 "ok" -- "$HYBEAM" check ../cases/top.prm)
(cd elsewhere && expect 0 "" -- "$HYBEAM" ../cases/top.prm --output out --quiet)
orig=elsewhere/out/top/original.prm
[[ -f $orig ]] || fail "no original.prm in elsewhere/out/top"
grep -q "^# >>> include 'parts/base.prm'" "$orig" || fail "original.prm lacks the include marker"
grep -q "set thickness = 0.008" "$orig" || fail "original.prm lacks the included text"
n_checked=$((n_checked + 3))
printf 'subsection geometry\n  set bogus = 1\nend\n' > cases/parts/bad_part.prm
printf 'set mode = fem\ninclude parts/bad_part.prm\n' > cases/with_bad_part.prm
expect 2 "Line <2> of file <cases/parts/bad_part.prm>" -- "$HYBEAM" check cases/with_bad_part.prm

# JSON: nested far too deep (deal.II's reader recurses per level), a list
# as a value, a list at the top level.
python3 -c "print('{\"a\":' * 20000 + '1' + '}' * 20000)" > deep.json
expect 2 "nests 20000 levels deep; allowed: at most 64" -- "$HYBEAM" check deep.json
printf '{"mode": "fem", "geometry": {"span": [0.1, 0.2]}}\n' > list.json
expect 2 "'geometry/span' is a list" -- "$HYBEAM" check list.json
printf '[{"mode": "fem"}]\n' > array.json
expect 2 "the top level is a list" -- "$HYBEAM" check array.json

# Numbers: subnormal, overflowing and huge integers name the entry.
sed 's/set thickness = 0.008/set thickness = 0.008\n  set breadth = 4.9e-324/' base.prm > subnormal.prm
expect 2 "geometry/breadth = 4.9e-324 is a subnormal number" -- "$HYBEAM" check subnormal.prm
sed 's/set span = 0.16/set span = 1e999/' base.prm > huge.prm
expect 2 "span" -- "$HYBEAM" check huge.prm
sed 's/set elements through thickness = 2/set elements through thickness = 99999999999999999999/' \
  base.prm > bigint.prm
expect 2 "elements through thickness" -- "$HYBEAM" check bigint.prm

# Control characters from a case file are shown escaped, never raw.
printf 'set mode = \033[2Jfem\n' > escape.prm
out=$("$HYBEAM" check escape.prm 2>&1)
rc=$?
n_checked=$((n_checked + 1))
[[ $rc -eq 2 ]] || fail "escape.prm: exit $rc, expected 2"
[[ "$out" == *'\x1b[2J'* ]] || fail "escape.prm: the message does not show the escape as \\x1b: $out"
[[ "$out" != *$'\033'* ]] || fail "escape.prm: the message holds a raw escape character"

# Runs that could never end or write without end are refused before any
# work: output and history intervals and the maximum step against the end
# time, and a particle spacing whose particles do not fit in memory.
sed 's/set output interval = 1e-6/set output interval = 1e-300/' base.prm > tiny_output.prm
expect 2 "run/output interval = 1e-300 s gives" -- "$HYBEAM" check tiny_output.prm
printf 'subsection output\n  set history interval = 1e-300\nend\n' | cat base.prm - > tiny_history.prm
expect 2 "output/history interval = 1e-300 s gives" -- "$HYBEAM" check tiny_history.prm
sed 's/set end time = 2e-6/set end time = 2e-6\n  set maximum time step = 1e-300/' base.prm > tiny_step.prm
expect 2 "run/maximum time step = 1e-300 s would take" -- "$HYBEAM" check tiny_step.prm
{ sed 's/set mode = fem/set mode = sph/' base.prm
  printf 'subsection sph\n  set particle spacing = 1e-8\nend\n'; } > tiny_dx.prm
expect 2 "SPH particles at sph/particle spacing = 1e-08 m" -- "$HYBEAM" check tiny_dx.prm
expect 2 "; allowed: a case that fits" -- "$HYBEAM" tiny_dx.prm --output out --quiet
[[ ! -e out/tiny_dx ]] || fail "the refused case left a run folder out/tiny_dx"
n_checked=$((n_checked + 1))

finish
