#!/usr/bin/env bash
# Reproduces the solids section of docs/EXPERIMENTS.md (issue 10): count sweeps against µ and
# f_po (the paper's Figs. 8, 11, 12, in space) for a sphere, an ellipsoid and the bundled
# non-convex mesh, K = 4, and |M3| against the pyramid's edge count m. Run from the repo root:
#   bash docs/exp/solid.sh        (needs `gaitmap` on PATH: cargo install --path .)
set -euo pipefail
out=docs/exp/solid
mkdir -p $out
N=32
for spec in "sphere sphere:10" "ellipsoid ellipsoid:10,7,5" "peanut data/peanut.obj"; do
  set -- $spec
  src="--shape $2 --samples $N --radius 1 --fingers 4"
  gaitmap sweep $src --mu 0.1:1.5:8 -o $out/$1-mu.csv --plot $out/$1-mu.svg --plot $out/$1-mu.png --log 2>/dev/null
  gaitmap sweep $src --mu 0.1:1.5:8 --adhesion 1.5 -o $out/$1-mu-adhesion.csv --plot $out/$1-mu-adhesion.svg --plot $out/$1-mu-adhesion.png --log 2>/dev/null
  gaitmap sweep $src --mu 0.5 --adhesion 0:3:7 -o $out/$1-adhesion.csv --plot $out/$1-adhesion.svg --plot $out/$1-adhesion.png --log 2>/dev/null
done
# |M3| against m: the m-edge pyramids nest in the 2m-edge ones, and all lie inside the cone.
echo "shape,m,M2,M3" > $out/edges.csv
for spec in "sphere sphere:10" "ellipsoid ellipsoid:10,7,5" "peanut data/peanut.obj"; do
  set -- $spec
  for m in 3 4 6 8 12 16 32; do
    gaitmap sweep --shape $2 --samples 48 --radius 1 --fingers 3 --mu 0.5 --cone-edges $m -o "$out/tmp.csv" 2>/dev/null
    tail -1 "$out/tmp.csv" | awk -F, -v s=$1 -v m=$m '{print s "," m "," $4 "," $5}' >> $out/edges.csv
  done
done
rm -f "$out/tmp.csv"
