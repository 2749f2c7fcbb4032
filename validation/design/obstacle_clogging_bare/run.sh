#!/bin/sh
# The bare outlet (the flat barrier, no obstacle) under the settings of
# configs/design/obstacle_clogging.json, with the study's seeds 1 and 2; writes seed1/ and seed2/.
# Checkpointed every 25 sqrt(d/g) as the study's runs are (`checkpoint_every`): resumable, and the
# pair forces summed in the same canonical order, so the same seed gives the same numbers.
# usage: sh validation/design/obstacle_clogging_bare/run.sh [BIN]   (from the repository's root)
BIN=${1:-./target/release/beltsim-rapier}
OUT=validation/design/obstacle_clogging_bare
for S in 1 2; do
  "$BIN" run --engine reference --set barrier.aperture=3 --set belt.velocity=1.0 \
    --set belt.friction=0.5 --set disks.count=400 --set run.mode=avalanches \
    --set run.max_crossings=null --set run.max_time=2500 --set clogging.avalanches=25 \
    --set clogging.clog_time=10 --set seed=$S --threads 1 --checkpoint "$OUT/ck$S" --checkpoint-every 25 --out "$OUT/seed$S" &
done
wait
