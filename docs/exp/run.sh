#!/usr/bin/env bash
# Reproduces docs/EXPERIMENTS.md: count sweeps (paper Figs. 8, 11, 12), plans (Figs. 9-10,
# 13-16) and the robustness check of Section 6, on the bundled part; and the README's map
# pictures (Figs. 6, 7) and solid surface. Every picture is written as SVG and PNG. Run from the
# repo root:
#   bash docs/exp/run.sh        (needs `gaitmap` on PATH: cargo install --path .)
set -euo pipefail
out=docs/exp
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
N=360
part="--shape data/part.csv --samples $N --radius 7"
gaitmap sweep $part --mu 0.3 --adhesion 0:10:11 -o $out/fig8-adhesion.csv --plot $out/fig8-adhesion.svg --plot $out/fig8-adhesion.png --log
gaitmap sweep $part --mu 0.05:2:14 -o $out/fig11-mu.csv --plot $out/fig11-mu.svg --plot $out/fig11-mu.png --log
gaitmap sweep $part --mu 0.05:1:11 --adhesion 1.5 -o $out/fig12-mu-adhesion.csv --plot $out/fig12-mu-adhesion.svg --plot $out/fig12-mu-adhesion.png --log
for mu in 0.2 0.3 0.6 1.5; do
  for fpo in 0 1.5; do
    gaitmap generate $part --fingers 3 --mu $mu --adhesion $fpo -o "$tmp/mu$mu-f$fpo.gmap" 2>/dev/null
  done
done
# Optimal search (weight 1) up to 360°; beyond, the weighted search (plans within 2× optimal).
echo "rotation,mu,adhesion,weight,regrasps,rolls,cost,achieved_deg,seconds" > $out/plans.csv
for spec in "147 0.3" "180 0.3" "220 0.3" "180 1.5" "220 1.5" "360 0.3" "360 1.5" "540 0.3" "720 0.3" "720 1.5"; do
  set -- $spec
  w=1; [ "$1" -gt 360 ] && w=2
  for fpo in 0 1.5; do
    gaitmap plan "$tmp/mu$2-f$fpo.gmap" --rotate "$1" --weight $w --json -o "$tmp/plan-$1-$2-$fpo.json" > /dev/null
    gaitmap validate-plan "$tmp/plan-$1-$2-$fpo.json" "$tmp/mu$2-f$fpo.gmap" > /dev/null
    python3 - "$tmp/plan-$1-$2-$fpo.json" "$1" "$2" "$fpo" "$w" >> $out/plans.csv <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
t = p["totals"]
print(f"{sys.argv[2]},{sys.argv[3]},{sys.argv[4]},{sys.argv[5]},{t['regrasps']},{t['rolls']},{t['cost']:.1f},{p['achieved_deg']:.1f},{p['search']['seconds']:.3f}")
PY
  done
done
gaitmap plan "$tmp/mu0.3-f0.gmap" --rotate 720 --weight 2 --render $out/plan-720-mu0.3 --force > /dev/null
gaitmap plan "$tmp/mu0.3-f1.5.gmap" --rotate 720 --weight 2 --render $out/plan-720-mu0.3-adhesion --force > /dev/null
# Section 6: plan with an under- and an over-estimated µ (no adhesion), replay against µ = 0.3.
for mu in 0.2 0.6; do
  gaitmap plan "$tmp/mu$mu-f0.gmap" --rotate 720 --weight 2 -o "$tmp/robust-$mu.json" > /dev/null
  echo "plan made with µ = $mu, replayed against the µ = 0.3 maps:"
  gaitmap validate-plan "$tmp/robust-$mu.json" "$tmp/mu0.3-f0.gmap" 2>&1 | sed "s|$tmp/||g" | head -4 || true
done | tee $out/robustness.txt
# The README's pictures: M2 without and with adhesion overlaid (Fig. 6), a D3 slice (Fig. 7),
# and the bundled mesh's sampled surface with a grasp of M3.
img=docs/img
gaitmap generate --shape data/part.csv --samples 180 --fingers 3 --mu 0.3 --radius 7 -o "$tmp/r-dry.gmap" 2>/dev/null
gaitmap generate --shape data/part.csv --samples 180 --fingers 3 --mu 0.3 --adhesion 1.5 --radius 7 -o "$tmp/r-wet.gmap" 2>/dev/null
gaitmap render "$tmp/r-dry.gmap" --map M2 --compare "$tmp/r-wet.gmap" -o $img/part-M2-compare.svg -o $img/part-M2-compare.png --force
gaitmap render "$tmp/r-wet.gmap" --map D3 --removed 30 -o $img/part-D3-removed30.svg -o $img/part-D3-removed30.png --force
gaitmap generate --shape data/peanut.obj --samples 300 --fingers 3 --mu 0.5 --radius 3 -o "$tmp/pea.gmap" 2>/dev/null
gaitmap render "$tmp/pea.gmap" --surface --grasp 8,102,124 -o $img/peanut-surface.svg -o $img/peanut-surface.png --force
