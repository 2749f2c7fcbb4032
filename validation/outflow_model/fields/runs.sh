#!/bin/sh
# Outlet profiles in the plateau (v = 6) at the smallest and largest aperture of the sweeps, to
# check the model's packing law and arch speed away from the fitted A = 8 d. Discharge mode (the
# sweeps' protocol: N = 1000, until 250 disks remain), reference engine, seed 1, mu = 0.5.
B=${BSR:-target/release/beltsim-rapier}
for A in 20 6; do
  D=validation/outflow_model/fields/A$A-v6
  nice -n 10 $B run --engine reference --set barrier.aperture=$A --set belt.velocity=6 \
    --set run.max_crossings=null --set run.max_time=1500 \
    --out $D --fields $D --fields-every 200 > $D.txt 2> $D.err
done
