#!/usr/bin/env bash
# Surface-only cost of the media code, at equal noise (issue #3, item 8).
#
# Renders the Cornell box with the current build and with a build of the last commit
# before media landed (bbbb681), alternating runs, and reports for each: render time,
# relative RMSE of luminance against its *own* converged reference (so only variance is
# measured, whatever each build converges to), and efficiency 1/(relMSE × time). Equal
# efficiency means equal cost at equal noise; the issue's bar is within 3 %.
#
#   bash benches/surface_only_vs_premedia.sh [OLD_BRUME] [SCENE]
# OLD_BRUME defaults to a worktree build at /work/wt/premedia (git worktree add … bbbb681;
# cargo build --release --bin brume).
set -euo pipefail
cd "$(dirname "$0")/.."
NEW=target/release/brume
OLD=${1:-/work/wt/premedia/target/release/brume}
SCENE=${2:-../shared/assets/obj/cornell-box/CornellBox-Original.obj}
W=128; H=128; SPP=64; REF_SPP=4096; RUNS=${RUNS:-5}
T=$(mktemp -d)
cargo build --release --bin brume >/dev/null
for who in new old; do
  B=$NEW; [ $who = old ] && B=$OLD
  $B render "$SCENE" -o "$T/ref_$who.exr" --width $W --height $H --spp $REF_SPP --seed 99 -q
done
for i in $(seq 1 "$RUNS"); do
  for who in new old; do
    B=$NEW; [ $who = old ] && B=$OLD
    s=$(date +%s.%N)
    $B render "$SCENE" -o "$T/${who}_$i.exr" --width $W --height $H --spp $SPP --seed "$i" -q
    e=$(date +%s.%N)
    rmse=$($NEW compare "$T/${who}_$i.exr" "$T/ref_$who.exr" | sed -E 's/.*all ([0-9.]+).*/\1/')
    echo "$who $i $(echo "$e - $s" | bc -l) $rmse"
  done
done | awk '{ t[$1]+=$3; r[$1]+=$4*$4; n[$1]++; print }
  END { for (w in t) { tm=t[w]/n[w]; m=r[w]/n[w]; printf "%s: mean time %.3f s, mean relMSE %.5f, efficiency %.2f\n", w, tm, m, 1/(m*tm) } }'
rm -rf "$T"
