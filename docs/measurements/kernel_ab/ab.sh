#!/bin/bash
# The fused GRU kernel (src/snapfit/models/gru_kernel.c) at two git revisions, A and B,
# linked into one C program (ab.c) that alternates them on the same inputs: forward and
# backward of SnapNet's encoder shape (conv k = 3 -> GRU, T' = 48) over 448 sequences
# (one 64-window batch of 7 joints), N sequences per call (28 = snapnet_step's 4-window
# chunk). Prints min and median ms of each and B/A, and whether every gradient is the
# same float in both (a change meant to keep the arithmetic must print "yes").
#
#   bash docs/measurements/kernel_ab/ab.sh REV_A REV_B [H=32] [N=28] [ROUNDS=40]
#
# Same compiler flags as models/gru_kernel.py. Run from the repository root.
set -euo pipefail
A=${1:?REV_A}; B=${2:?REV_B}; H=${3:-32}; N=${4:-28}; R=${5:-40}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
FL="-O3 -march=native -mprefer-vector-width=512 -fno-math-errno -fno-trapping-math
    -ffinite-math-only -fno-signed-zeros -freciprocal-math -fassociative-math -fopenmp-simd"
for v in A B; do
  rev=${!v}
  mkdir -p "$tmp/$v"
  git show "$rev:src/snapfit/models/gru_kernel.c" > "$tmp/$v/gru_kernel.c"
  git show "$rev:src/snapfit/models/gru_kernel.h" > "$tmp/$v/gru_kernel.h"
  # shellcheck disable=SC2086
  ${CC:-cc} $FL -c -I"$tmp/$v" -Dgru_forward=${v}_gru_forward -Dgru_backward=${v}_gru_backward \
    -o "$tmp/$v.o" "$tmp/$v/gru_kernel.c"
done
${CC:-cc} -O2 -o "$tmp/ab" "$here/ab.c" "$tmp/A.o" "$tmp/B.o" -lm
echo "A = $A, B = $B, $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
"$tmp/ab" "$H" "$N" "$R"
