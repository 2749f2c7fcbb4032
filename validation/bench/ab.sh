#!/bin/bash
# Paired A/B bench: ab.sh BIN_A BIN_B DISKS STEPS PAIRS [THREADS]
A=$1; B=$2; N=${3:-2000}; S=${4:-20000}; P=${5:-5}; T=${6:-1}
for i in $(seq 1 $P); do
  a=$($A bench --engine reference --disks $N --steps $S --threads $T --json 2>/dev/null | python3 -c "import json,sys; print(json.loads(sys.stdin.readline())['particle_steps_per_second'])")
  b=$($B bench --engine reference --disks $N --steps $S --threads $T --json 2>/dev/null | python3 -c "import json,sys; print(json.loads(sys.stdin.readline())['particle_steps_per_second'])")
  python3 -c "print('A %.3e  B %.3e  B/A %.3f' % ($a, $b, $b/$a))"
done
