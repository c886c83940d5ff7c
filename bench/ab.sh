#!/bin/bash
# A/B timing of two (or more) builds of one benchmark binary, taking turns
# in the same minutes (the VM's speed drifts by up to 1.4x within minutes,
# so only alternating runs compare). One core (taskset -c 1).
# usage: bench/ab.sh ROUNDS FILTER BIN...
#   e.g. bench/ab.sh 10 "BM_Q2_impact/" /tmp/old/bench_fem build/bench/bench_fem
# Prints, per binary and benchmark, the minimum and every run of the
# benchmark's ns_per_* counter (bench_fem, bench_sph).
R=$1; F=$2; shift 2
for r in $(seq "$R"); do for b in "$@"; do
  taskset -c 1 "$b" --benchmark_filter="$F" 2>&1 |
    grep -o "^[A-Za-z][A-Za-z0-9_/:]*.*ns_per_[a-z_]*=[0-9.]*k\?" |
    awk -v b="$b" '{n=$1; v=$NF; sub(/.*=/,"",v); if (v ~ /k$/) {sub(/k$/,"",v); v=v*1000}; print b, n, v}'
done; done | awk '{k=$1" "$2; if(!(k in m)||$3<m[k]) m[k]=$3; all[k]=all[k]" "int($3)}
  END{for(k in m) print k, "min", m[k], "all", all[k]}' | sort -k2,2 -k1,1
