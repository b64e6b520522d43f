#!/usr/bin/env bash
# Side-by-side: brume vs Mitsuba 3 (scalar_spectral, volpath) on the Blender-exported
# fogfield scene at 320x180, 2 threads, on this machine, back to back. Both are scored by
# the relative RMSE of luminance against the converged Mitsuba reference
# (../shared/peers/refs/fogfield_ref_mitsuba_llvm_ad_spectral_2048spp.exr).
#   MITSUBA_PY=/path/to/venv/bin/python bash benches/fogfield_vs_mitsuba.sh
# Needs a release build of brume and a Python with mitsuba==3.9.1 (and OpenEXR, numpy),
# e.g. from ../shared/peers/setup.sh. Prints a Markdown table.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PEERS="$ROOT/../shared/peers"
PY="${MITSUBA_PY:-/tmp/peers-venv/bin/python}"
BRUME="${BRUME_BIN:-$ROOT/target/release/brume}"
OUT="${OUT:-$(mktemp -d)}"
REF="$PEERS/refs/fogfield_ref_mitsuba_llvm_ad_spectral_2048spp.exr"
SCENE="$PEERS/scenes/fogfield.glb"
BRUME_SPP="${BRUME_SPP:-32 64 128 256}"
MITSUBA_SPP="${MITSUBA_SPP:-64 256}"
echo "| renderer | spp | render s | rel. RMSE vs reference | mean-luminance ratio |"
echo "|---|---|---|---|---|"
for spp in $MITSUBA_SPP; do
  "$PY" "$PEERS/scene_mitsuba.py" --spp "$spp" --threads 2 --variant scalar_spectral --out "$OUT/mi_$spp" > "$OUT/mi_$spp.log" 2>&1
  t=$("$PY" -c "import json,sys; print('%.2f' % json.load(open(sys.argv[1]))['render_s'])" "$OUT/mi_$spp.json")
  # Mitsuba 3.9.1's film divides by 106.750 nm instead of the exact ∫ȳ = 106.857 nm; the
  # reference was rescaled by 1/1.0010002 for brume's convention (peers/README.md), so the
  # raw render is compared as is: the 0.1 % shows up only in the ratio.
  c=$("$BRUME" compare "$OUT/mi_$spp.exr" "$REF")
  echo "| Mitsuba 3 scalar_spectral | $spp | $t | $(echo "$c" | sed -E 's/.*all ([0-9.]+).*/\1/') | $(echo "$c" | sed -E 's/.*A\/B = ([0-9.]+);.*/\1/') |"
done
for spp in $BRUME_SPP; do
  log=$("$BRUME" render "$SCENE" --width 320 --height 180 --spp "$spp" --threads 2 -o "$OUT/b_$spp.png" --exr "$OUT/b_$spp.exr" 2>&1 | tail -n 1)
  t=$(echo "$log" | sed -E 's/.* in ([0-9.]+) s .*/\1/')
  c=$("$BRUME" compare "$OUT/b_$spp.exr" "$REF")
  echo "| brume | $spp | $t | $(echo "$c" | sed -E 's/.*all ([0-9.]+).*/\1/') | $(echo "$c" | sed -E 's/.*A\/B = ([0-9.]+);.*/\1/') |"
done
