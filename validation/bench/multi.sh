#!/bin/bash
# multi.sh N STEPS ROUNDS THREADS BIN...: the reference engine bench of each binary in turn, ROUNDS times;
# the best and the median rate of each and their ratios to the first binary's (isa.md)
N=$1; S=$2; R=$3; T=$4; shift 4
for i in $(seq 1 $R); do for b in "$@"; do
  r=$($b bench --engine reference --disks $N --steps $S --threads $T --json 2>/dev/null | python3 -c "import json,sys; print(json.loads(sys.stdin.readline())['particle_steps_per_second'])")
  echo "$b $r"; done; done | python3 -c "
import sys, statistics as st
d={}
for l in sys.stdin:
    k,v=l.split(); d.setdefault(k,[]).append(float(v))
base=None
for k,v in d.items():
    b,m=max(v),st.median(v)
    if base is None: base=(b,m)
    print('%-28s best %.3e median %.3e  /first best %.3f median %.3f  n=%d' % (k.split('/')[-1], b, m, b/base[0], m/base[1], len(v)))
"
