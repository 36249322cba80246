#!/usr/bin/env bash
# The planner experiments of docs/EXPERIMENTS.md ("The planner at scale", issue 9): plans
# against the sampling N, against the finger radius, and the search's time and memory against
# N before and after the redesign. Run from the repo root (about 15 minutes on 2 cores):
#   OLD=/path/to/gaitmap-before bash docs/exp/planner.sh [convergence] [finger] [scaling]
# (no argument: all three; OLD is needed for scaling only).
# `gaitmap` on PATH (cargo install --path .). OLD is a build of b267551, the planner before
# issue 9:  git worktree add /tmp/before b267551 && cargo build --release --manifest-path
# /tmp/before/Cargo.toml && OLD=/tmp/before/target/release/gaitmap. The plot needs matplotlib
# (pip install matplotlib).
set -euo pipefail
out=docs/exp
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
limit=150
parts=${*:-convergence finger scaling}
want() { [[ " $parts " == *" $1 "* ]]; }

# plan BIN CSV PREFIX MAP ARGS...: one CSV row (status ok, stopped = a budget, timeout).
plan() {
  local bin=$1 csv=$2 prefix=$3 map=$4
  shift 4
  local status=ok
  /usr/bin/time -f "%e %M" -o "$tmp/time" timeout $limit "$bin" plan "$map" "$@" --json -o "$tmp/plan.json" \
    > /dev/null 2> "$tmp/err" || status=$([ $? -eq 124 ] && echo timeout || echo stopped)
  read -r secs kb < <(tail -1 "$tmp/time")
  if [ $status = ok ]; then
    gaitmap validate-plan "$tmp/plan.json" "$map" > /dev/null
    python3 -c "import json,sys; p=json.load(open(sys.argv[1])); t=p['totals']
print(f\"{t['cost']:.2f},{t['regrasps']},{p['search']['expansions']}\")" "$tmp/plan.json" > "$tmp/res"
  else
    echo ",," > "$tmp/res"
  fi
  echo "$prefix,$status,$(cat "$tmp/res"),$secs,$((kb / 1024))" >> "$csv"
}

maps() { # N FPO R: the map file for the bundled part at µ = 0.3
  local f="$tmp/part-$1-$2-$3.gmap"
  [ -e "$f" ] || gaitmap generate --shape data/part.csv --samples "$1" --fingers 3 --mu 0.3 \
    --adhesion "$2" --radius "$3" -o "$f" 2> /dev/null
  echo "$f"
}

# 1. Convergence: 360° and 720° against N, dry and with adhesion; weight 1, and where that
# stops at the budget (1 M expansions), weight 1.5 too.
if want convergence; then
csv=$out/planner-convergence.csv
echo "n,adhesion,rotation,weight,status,cost,regrasps,expansions,seconds,max_rss_mb" > $csv
for n in 120 240 360 720 1440; do
  for fpo in 0 1.5; do
    for rot in 360 720; do
      m=$(maps $n $fpo 7)
      plan gaitmap $csv "$n,$fpo,$rot,1" "$m" --rotate $rot --max-expansions 1000000
      tail -1 $csv | grep -q ",ok," || plan gaitmap $csv "$n,$fpo,$rot,1.5" "$m" --rotate $rot --weight 1.5
    done
  done
done
fi

# 2. The paper's short rotations with larger fingers: distance-optimal plans and the fewest
# re-grasps any plan needs, N = 240.
if want finger; then
csv=$out/planner-finger.csv
echo "radius,adhesion,rotation,objective,status,cost,regrasps,expansions,seconds,max_rss_mb" > $csv
for r in 7 14 20 26; do
  for fpo in 0 1.5; do
    for rot in 147 180 220; do
      for objective in distance regrasps; do
        plan gaitmap $csv "$r,$fpo,$rot,$objective" "$(maps 240 $fpo $r)" --rotate $rot --objective $objective
      done
    done
  done
done
fi

# 3. Time and memory against N, before and after: 360°, no adhesion, weight 1.
if want scaling; then
OLD=${OLD:?set OLD to a gaitmap build of b267551 (see the header)}
csv=$out/planner-scaling.csv
echo "planner,n,status,cost,regrasps,expansions,seconds,max_rss_mb" > $csv
for n in 120 240 360 720 1440; do
  plan "$OLD" $csv "before,$n" "$(maps $n 0 7)" --rotate 360
  plan gaitmap $csv "after,$n" "$(maps $n 0 7)" --rotate 360
done
python3 docs/exp/plot_planner.py $csv $out/planner-scaling
fi
