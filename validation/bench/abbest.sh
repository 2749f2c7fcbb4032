#!/bin/bash
# Best-of A/B bench: abbest.sh BIN_A BIN_B DISKS STEPS RUNS [THREADS]: the two binaries in turn, RUNS times;
# the best and the median rate of each (on a noisy VM the best is the least disturbed run)
A=$1; B=$2; N=${3:-2000}; S=${4:-20000}; P=${5:-10}; T=${6:-1}
for i in $(seq 1 $P); do
  for X in A B; do
    bin=${!X}
    r=$($bin bench --engine reference --disks $N --steps $S --threads $T --json 2>/dev/null | python3 -c "import json,sys; print(json.loads(sys.stdin.readline())['particle_steps_per_second'])")
    echo "$X $r"
  done
done | python3 -c "
import sys, statistics as st
d={'A':[],'B':[]}
for l in sys.stdin:
    k,v=l.split(); d[k].append(float(v))
for k in 'AB': print(k, 'best %.3e median %.3e' % (max(d[k]), st.median(d[k])))
print('B/A best %.3f median %.3f' % (max(d['B'])/max(d['A']), st.median(d['B'])/st.median(d['A'])))
"
