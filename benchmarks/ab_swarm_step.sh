#!/bin/bash
# Interleaved A/B timing of builds of crates/fsapio-core/examples/swarm_step/main.rs.
#
#   benchmarks/ab_swarm_step.sh KIND N STEPS THREADS REPEATS BINARY...
#   e.g. benchmarks/ab_swarm_step.sh crossing 100000 8 2 5 /tmp/before target/release/examples/swarm_step
#   (CONTROLLER=cbf EXTRA=uncapped pass the example's optional arguments)
#
# Runs every binary once per round, REPEATS rounds, with RAYON_NUM_THREADS=THREADS, and
# prints each binary's best wall ms per step and best CPU ms per step (all threads). Interleaving and best-of matter on a shared
# machine: single timings of one binary varied by ±7% or more here. Build the "before"
# binary first (cargo build --release --example swarm_step; cp it away), then check with
# `swarm_step digest` that a change meant to be bit-identical prints the same hashes.
set -euo pipefail
kind=$1 n=$2 steps=$3 threads=$4 repeats=$5
shift 5
controller=${CONTROLLER:-fsa-apf} extra=${EXTRA:-}
declare -A best cpu
for _ in $(seq "$repeats"); do
  for binary in "$@"; do
    # shellcheck disable=SC2086
    line=$(RAYON_NUM_THREADS=$threads "$binary" "$kind" "$n" "$steps" "$controller" $extra)
    ms=$(sed -E 's/.*: ([0-9.]+) ms per step.*/\1/' <<<"$line")
    cpu_ms=$(sed -E 's/.*cpu ([0-9.]+) ms per step.*/\1/' <<<"$line")
    best[$binary]=$(python3 -c "print(min(${best[$binary]:-1e300}, $ms))")
    cpu[$binary]=$(python3 -c "print(min(${cpu[$binary]:-1e300}, $cpu_ms))")
  done
done
for binary in "$@"; do
  echo "$kind N=$n steps=$steps $controller $extra threads=$threads  $binary: best ${best[$binary]} ms per step, cpu ${cpu[$binary]} ms per step"
done
