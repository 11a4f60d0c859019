#!/usr/bin/env bash
# Issue 14's study benchmark: bench/study-1000.toml (1,000 samples) on 1 thread, 2 threads and
# 2 MPI ranks of 1 thread, in alternating rounds (the machine's load the same for each ratio).
# Prints the wall times, the time per sample, the speed-ups (goal >= 1.8 each) and the overhead of
# MPI over threads on this machine (2 ranks against 2 threads; goal < 5 %).
#   bench/study_scaling.sh [BUILD_DIR] [ROUNDS]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
rounds=${2:-3}
cli=$build/apps/stallflutter
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
study=$here/study-1000.toml

wall() {  # seconds of wall time of "$@", its output discarded
  local start end
  start=$(date +%s.%N)
  "$@" >/dev/null
  end=$(date +%s.%N)
  awk -v s="$start" -v e="$end" 'BEGIN {printf "%.3f", e - s}'
}

declare -a one two ranks
for ((r = 0; r < rounds; ++r)); do
  one+=("$(wall "$cli" study "$study" --out "$work/one.csv" --threads 1)")
  two+=("$(wall "$cli" study "$study" --out "$work/two.csv" --threads 2)")
  ranks+=("$(wall mpirun --oversubscribe --allow-run-as-root -n 2 "$cli" study "$study" --out "$work/mpi.csv" --threads 1)")
  cmp -s "$work/one.csv" "$work/two.csv" && cmp -s "$work/one.csv" "$work/mpi.csv" || { echo "the files differ" >&2; exit 1; }
done

median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
m1=$(median "${one[@]}"); m2=$(median "${two[@]}"); mr=$(median "${ranks[@]}")
printf '1 thread   %s s\n2 threads  %s s\n2 ranks    %s s\n' "${one[*]}" "${two[*]}" "${ranks[*]}"
awk -v a="$m1" -v b="$m2" -v c="$mr" 'BEGIN {
  printf "per sample %.2f ms (1 thread: the wall time in ms over the 1000 samples)\n", 1000 * a / 1000
  printf "speed-up 1 -> 2 threads %.2f, 1 -> 2 ranks %.2f (goal >= 1.8)\n", a / b, a / c
  printf "MPI over threads %+.1f %% (goal < 5 %%)\n", 100 * (c / b - 1)
}'
