#!/bin/bash
# Sharding benchmark (issue targets): N shards of one request run one after another against the
# unsharded run, in the same invocation; prints each shard's time and peak memory, the total
# against the unsharded time, and the most expensive shard against the cheapest. Every run is
# repeated REPEAT times (default 3) and its fastest time kept: this machine is shared, and a
# half-second shard is easily slowed by a third by a neighbour.
#
#   [TMPDIR=/dev/shm] scripts/bench-shards.sh [SHARDS] [GENERATE_FLAGS...]   (TMPDIR: where the files go)
# default: 8 shards of the bundled part, N = 2000, K = 3, µ = 0.3, r = 7, no adhesion.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
gaitmap=${GAITMAP:-$root/target/release/gaitmap}
shards=${1:-8}
shift || true
flags=("$@")
[ ${#flags[@]} -gt 0 ] || flags=(--shape "$root/data/part.csv" --samples 2000 --fingers 3 --mu 0.3 --radius 7 --backend cpu)
work=$(mktemp -d "${TMPDIR:-/tmp}/gaitmap-bench-shards.XXXXXX")
trap 'rm -rf "$work"' EXIT
repeat=${REPEAT:-3}
run() { # prints "seconds peak-KB", the fastest of $repeat runs; a failed run stops the script
  for _ in $(seq "$repeat"); do
    if ! /usr/bin/time -f "%e %M" -o "$work/time" "$gaitmap" generate "${flags[@]}" --force "$@" 2>"$work/err"; then
      echo "bench-shards: gaitmap generate $* failed:" >&2; cat "$work/err" >&2; kill $$; exit 1
    fi
    cat "$work/time"
  done | sort -n | head -1
}
read -r whole whole_kb < <(run -o "$work/whole.gmap")
total=0 max=0 min=
for i in $(seq 0 $((shards - 1))); do
  read -r t kb < <(run --shard "$i/$shards" -o "$work/part-$i.gmap")
  echo "shard $i/$shards: $t s, $kb KB peak"
  total=$(echo "$total + $t" | bc)
  max=$(echo "if ($t > $max) $t else $max" | bc)
  min=$(if [ -z "$min" ]; then echo "$t"; else echo "if ($t < $min) $t else $min" | bc; fi)
done
"$gaitmap" merge "$work"/part-*.gmap -o "$work/merged.gmap" 2>/dev/null
cmp -s "$work/whole.gmap" "$work/merged.gmap" && same=yes || same=NO
echo "unsharded: $whole s, $whole_kb KB peak"
ratio() { if [ "$(echo "$2 > 0" | bc)" = 1 ]; then echo "scale=$3; $1 / $2" | bc; else echo "n/a (a run under 0.01 s)"; fi; }
echo "shards in all: $total s ($(ratio "$total" "$whole" 3)x the unsharded run); most/least expensive shard: $(ratio "$max" "$min" 2)x; merged file identical: $same"
