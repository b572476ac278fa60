#!/bin/sh
# Runs the measurements of docs/limits.md: peak RSS and wall time of one layout (stride 1) per
# size, on the matrix path and the matrix-free path. Build first:
#   c++ -std=c++17 -O2 -march=native -DNDEBUG -I include -I /usr/include/eigen3 \
#       scripts/limits/measure_limits.cpp -o /tmp/measure_limits
# Never run a size whose estimate (docs/limits.md) is above the machine's memory.
BIN=${BIN:-/tmp/measure_limits}
run() { /usr/bin/time -f "  peak RSS %M KB, wall %e s" "$BIN" "$@" 2>&1; }
for m in 1000 2000 4000 8000 12000; do run $m 1000 matrix; done
for t in 10000 100000 1000000; do run 141 $t matrix; done
for m in 8000 32000 100000 200000; do run $m 1000 matrix-free; done
run 8000 1000 matrix float
