#!/usr/bin/env bash
# GPU check for a maintainer on a machine with a real GPU (aim: under 5 minutes on one H100,
# build included). Builds in release, names the adapter, checks GPU = reference bit for bit
# (the parity tests, plus every block `gaitmap bench` sees on large inputs), and benchmarks M3
# and D3 at N = 2048 and 4096, and the solid kernels on the bundled mesh (M3 dry, D3 and D4 with
# adhesion). Writes adapters.txt, parity.log (planar and solid parity), bench-*.json and
# generate-N4096.txt to OUTDIR.
#
#   scripts/gpu-check.sh OUTDIR [--adapter NAME]
set -euo pipefail
out=${1:?usage: scripts/gpu-check.sh OUTDIR [--adapter NAME]}
shift
adapter=()
[ "${1:-}" = "--adapter" ] && adapter=(--adapter "$2")
mkdir -p "$out"
cd "$(dirname "$0")/.."
ldconfig -p | grep -q libvulkan || echo "warning: no libvulkan in ldconfig; wgpu will find no Vulkan adapter" >&2

cargo build --release --locked
G=target/release/gaitmap
"$G" adapters | tee "$out/adapters.txt"

# Parity: one test body per backend, every word compared with the reference.
GAITMAP_REQUIRE_GPU=1 cargo test --release --locked -- parity::gpu shaders 2>&1 | tee "$out/parity.log" | tail -3

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for n in 2048 4096; do
  "$G" sample --shape data/part.csv --samples "$n" --radius 7 -o "$tmp/p$n.csv"
  "$G" bench --contacts "$tmp/p$n.csv" --fingers 3 --mu 0.3 --radius 7 --maps M3 \
    --backends gpu,cpu --seconds 20 "${adapter[@]}" --json > "$out/bench-M3-N$n.json"
  "$G" bench --contacts "$tmp/p$n.csv" --fingers 3 --mu 0.3 --adhesion 1.5 --radius 7 --maps D3 \
    --backends gpu,cpu --seconds 20 "${adapter[@]}" --json > "$out/bench-D3-N$n.json"
  "$G" bench --contacts "$tmp/p$n.csv" --fingers 3 --mu 0.3 --radius 7 --maps M3 \
    --backends gpu,cpu --seconds 20 "${adapter[@]}" | tail -5
done
# Solids (SPEC §5): the bundled non-convex mesh, GPU against CPU.
"$G" bench --shape data/peanut.obj --samples 400 --fingers 3 --mu 0.5 --radius 1 --maps M3 \
  --backends gpu,cpu --seconds 10 "${adapter[@]}" --json > "$out/bench-solid-M3.json"
"$G" bench --shape data/peanut.obj --samples 400 --fingers 3 --mu 0.5 --adhesion 1.5 --radius 1 --maps D3 \
  --backends gpu,cpu --seconds 10 "${adapter[@]}" --json > "$out/bench-solid-D3.json"
"$G" bench --shape data/peanut.obj --samples 120 --fingers 4 --mu 0.5 --adhesion 1.5 --radius 1 --maps D4 \
  --backends gpu,cpu --seconds 10 "${adapter[@]}" | tail -4
# End to end, file write included: every map of K = 3 at N = 4096 (about 5.6 GB).
start=$(date +%s.%N)
"$G" generate --contacts "$tmp/p4096.csv" --fingers 3 --mu 0.3 --radius 7 --backend gpu "${adapter[@]}" -o "$tmp/m.gmap" 2>&1 | tee "$out/generate-N4096.txt"
end=$(date +%s.%N)
bits=$(python3 -c "from math import comb; n=4096; print(n + comb(n,2) + comb(n,3) + n*n + comb(n,2)*n)")
python3 -c "print(f'end to end: {$bits} tuples in {$end - $start:.2f} s = {$bits / ($end - $start):.3e} tuples/s')" | tee -a "$out/generate-N4096.txt"
