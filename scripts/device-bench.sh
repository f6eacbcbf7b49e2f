#!/bin/bash
# Issues 12's and 17's real-GPU figures on a lent device machine (one NVIDIA H100/H200; no Rust
# and no network there), in two halves:
#   here:  scripts/device-bench.sh prepare   (release build, stripped binary in .device/,
#          the Vulkan loader's packages in .gl/, both ignored by git)
#   there: the device tool's `run` with carry [".device", ".gl"] and the command
#          `scripts/device-bench.sh run`; the bench's output comes back as $OUT/bench.txt.
# The bench prints the adapter's name, its nominal memory bandwidth and, per size, the
# share of that limit the step reaches (docs/benchmarks.md, physical limit).
set -euo pipefail
case "${1:-}" in
prepare)
  cargo build --release --locked
  mkdir -p .device .gl /tmp/amd64/partial
  strip -o .device/sphview target/release/sphview
  grep -qx '/.device/' .git/info/exclude || printf '/.device/\n/.gl/\n' >> .git/info/exclude
  o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
  # shellcheck disable=SC2086
  apt-get $o update >/dev/null
  # shellcheck disable=SC2086
  (cd .gl && apt-get $o download libvulkan1 >/dev/null)
  du -sh .device .gl
  ;;
run)
  for f in .gl/*.deb; do dpkg -x "$f" /; done
  ldconfig
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/bench.txt"
  .device/sphview bench --backend gpu --sizes 100000,1000000,4000000 --seconds 3 2>&1 | tee -a "$OUT/bench.txt"
  # Issue 17's figures: the incompressible solver's step at 100k and 1M (the peer dam
  # break scaled), per pass, and the peer dam break itself run to 1 s.
  .device/sphview bench --backend gpu --scene scenes/experimental/peer-dam-break-dfsph.toml \
    --sizes 100000,1000000 --seconds 3 2>&1 | tee -a "$OUT/bench.txt"
  .device/sphview run scenes/experimental/peer-dam-break-dfsph.toml --backend gpu --quiet 2>&1 | tee -a "$OUT/bench.txt"
  ;;
*)
  echo "usage: scripts/device-bench.sh prepare|run" >&2
  exit 2
  ;;
esac
