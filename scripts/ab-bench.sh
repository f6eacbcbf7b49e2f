#!/bin/bash
# A/B of two sphview binaries on one machine, alternated so that host noise hits both:
# `sphview bench` at 10k and 100k particles (two rounds), at 1M (one), and the viewer at
# 20k particles under Xvfb (drawing alone, then live). Needs xvfb for the viewer part.
# usage: scripts/ab-bench.sh BASE_BINARY NEW_BINARY OUT_DIR
set -u
base=${1:?usage: ab-bench.sh BASE NEW OUT}; new=${2:?}; out=${3:?}
mkdir -p "$out"
bin() { if [ "$1" = base ]; then echo "$base"; else echo "$new"; fi; }
for round in 1 2; do
  for b in base new; do
    echo "== $b round $round $(date +%T) load $(cut -d' ' -f1 /proc/loadavg)"
    "$(bin $b)" bench --sizes 10000,100000 --seconds 3 2>&1 | grep -v XDG
  done
done > "$out/bench.txt"
for b in base new; do
  echo "== $b 1M $(date +%T)"
  "$(bin $b)" bench --sizes 1000000 --seconds 2 2>&1 | grep -v XDG
done > "$out/bench1m.txt"
if command -v Xvfb >/dev/null; then
  Xvfb :74 -screen 0 1280x720x24 >/dev/null 2>&1 & xp=$!; sleep 1
  for b in base new; do
    for mode in --paused ""; do
      echo "== $b 20k $mode"
      DISPLAY=:74 timeout 200 "$(bin $b)" view --particles 20000 --exit-after-frames 40 $mode 2>&1 | tail -1
    done
  done > "$out/view.txt"
  kill $xp
fi
echo "results in $out"
