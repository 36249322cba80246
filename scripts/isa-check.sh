#!/usr/bin/env bash
# The CPU backend's kernels are compiled once per instruction set and picked at run time
# (AVX-512, AVX2+FMA, baseline x86-64). A build machine with AVX-512 runs only the first, so
# this runs the others under qemu's user-mode emulation (CPU models Haswell: AVX2 and FMA, no
# AVX-512; qemu64: baseline) and compares every map file with the reference's, byte for byte.
# Usage: scripts/isa-check.sh GAITMAP_BINARY   (installs Debian's qemu-user when missing)
set -euo pipefail
bin=$(realpath "${1:?usage: scripts/isa-check.sh GAITMAP_BINARY}")
cd "$(dirname "$0")/.."
if [ "$(uname -m)" != x86_64 ]; then
  echo "isa-check: not an x86-64 machine; nothing to emulate"
  exit 0
fi
if ! command -v qemu-x86_64 >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -qq qemu-user >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq qemu-user >/dev/null; }
fi
work=$(mktemp -d /tmp/gaitmap-isa.XXXXXX)
trap 'rm -rf "$work"' EXIT
"$bin" sample --shape data/part.csv --samples 40 --radius 7 -o "$work/c.csv" >/dev/null
failed=0
while read -r args; do
  # shellcheck disable=SC2086 # the case's arguments are meant to split
  "$bin" generate --contacts "$work/c.csv" --fingers 4 --radius 7 $args --backend reference -o "$work/ref.gmap" >/dev/null 2>&1
  for model in Haswell qemu64; do
    # shellcheck disable=SC2086
    qemu-x86_64 -cpu "$model" "$bin" generate --contacts "$work/c.csv" --fingers 4 --radius 7 $args \
      --backend cpu -o "$work/$model.gmap" >/dev/null 2>"$work/err" || { cat "$work/err"; failed=1; continue; }
    if cmp -s "$work/ref.gmap" "$work/$model.gmap"; then
      echo "isa-check: $model [$args]: identical to the reference"
    else
      echo "isa-check: $model [$args]: DIFFERS from the reference"
      failed=1
    fi
  done
done <<'CASES'
--mu 0.3
--mu 0 --adhesion 1.5
--mu 0.3 --adhesion 1.5 --wext 0.1,-1,0.2
--mu 0.5 --adhesion 0.7 --adhesion-model eq7 --wext 0,-0.3,0
CASES
exit "$failed"
