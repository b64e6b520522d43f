#!/usr/bin/env bash
# Side-by-side: brume vs Blender Cycles (CPU, through the peers venv) on the Blender-made
# many-light scenes ../shared/peers/lanterns/lanterns.glb and lanterns_fog.glb at 320x180,
# 2 threads, on this machine, back to back (issue 11, item 6).
#
#   bash benches/lanterns_vs_cycles.sh                         # today's sampler, both scenes
#   LIGHT_SAMPLERS="bvh power" bash benches/lanterns_vs_cycles.sh   # brume once per sampler
#
# Needs a release build of brume and the peers venv (bash ../shared/peers/setup.sh: bpy
# 5.2.3, numpy, OpenEXR). Prints one Markdown table per scene to stdout (progress goes to
# stderr); renders and logs stay in $OUT.
#
# What is measured (see benches/two_seed_error.py for the formulas):
# * Noise, not bias: brume's mean still differs from Cycles' by ~10 % (Principled fidelity,
#   a separate issue), so each renderer is scored by the two-seed estimate: two independent
#   renders A, B at the same spp give relRMSE = sqrt(mean((Y_A - Y_B)^2) / 2) / mean(Y)
#   (luminance Y). Also per 8x8-pixel block means, and the share of the squared difference in
#   the worst 0.1 % of pixels (fireflies). The error of seed A against the Cycles reference
#   (refs/, divided by 106.857 to brume's units) and the mean-luminance ratio are printed for
#   information; they include the reference's own noise (0.062 / 0.19 per pixel) and the bias.
# * Time: Cycles: the `render_s` its script writes (bpy.ops.render.render: sync, BVH and
#   sampling; the bpy start-up and scene build are not counted); brume: the "in X s" of its
#   stats line (the render passes; load and BVH build not counted; they take well under a
#   second here). Each row's time is the mean over its two seeds. The same again in CPU
#   seconds (all threads): Cycles' process CPU time over the same render call, brume's
#   user + sys for the whole process (load and BVH included, ~0.1 s). On a shared machine
#   the wall-clock times swing with the other jobs (2-3x between two runs seen), the CPU
#   times much less, so the CPU ratio is the steadier figure; both are printed.
# * Equal-error time: the time brume needs to reach Cycles' 64-spp two-seed error,
#   interpolated log-log between brume's measured (time, error) points around the crossing
#   (extrapolated along error ~ 1/sqrt(t) outside them), and its ratio to Cycles' time.
#
# Runtime of one default run (both scenes, CYCLES_SPP=64, BRUME_SPP="16 32 64 128 256",
# two seeds, no LIGHT_SAMPLERS): 15 min on the shared 2-core VM while other builds ran
# (load ~5.5), 2026-12-18: Cycles ~3 min (bpy start-up included), brume ~12 min (3.5 clear,
# 8.5 mist). Each entry of LIGHT_SAMPLERS is one brume pass (~12 min at today's speed), so
# LIGHT_SAMPLERS="bvh power" takes ~27 min; trim with SCENES or FOG_BRUME_SPP.
#
# Env overrides:
#   SCENES          scenes to run (default "lanterns lanterns_fog")
#   CYCLES_SPP      Cycles spp list; the first is the equal-error target (default 64)
#   BRUME_SPP       brume spp list (default "16 32 64 128 256")
#   FOG_BRUME_SPP   brume spp list for lanterns_fog (default: BRUME_SPP)
#   SEEDS           two seeds, used by both renderers (default "1 2"; the references use
#                   101/102 and 201/202, so keep clear of those)
#   LIGHT_SAMPLERS  brume --light-sampler values to run, e.g. "bvh power" (default empty:
#                   no flag, brume's default sampler)
#   THREADS         threads for both (default 2)
#   BRUME_BIN       brume binary (default target/release/brume)
#   PY              the peers venv's python (default /tmp/peers-venv/bin/python)
#   PEERS           the peers directory (default ../shared/peers beside the repository)
#   OUT             work directory for renders and logs (default: a new mktemp -d)
#   SKIP_CYCLES=1   reuse the Cycles renders already in $OUT (rerun brume only)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PEERS="${PEERS:-$ROOT/../shared/peers}"
LAN="$PEERS/lanterns"
PY="${PY:-/tmp/peers-venv/bin/python}"
BRUME="${BRUME_BIN:-$ROOT/target/release/brume}"
OUT="${OUT:-$(mktemp -d)}"
SCENES="${SCENES:-lanterns lanterns_fog}"
CYCLES_SPP="${CYCLES_SPP:-64}"
BRUME_SPP="${BRUME_SPP:-16 32 64 128 256}"
FOG_BRUME_SPP="${FOG_BRUME_SPP:-$BRUME_SPP}"
SEEDS="${SEEDS:-1 2}"
THREADS="${THREADS:-2}"
LIGHT_SAMPLERS="${LIGHT_SAMPLERS:-}"
BG="0.01,0.012,0.02"   # the World colour, W m^-2 sr^-1 (Blender units, as the file's emission)
SCALE=106.857          # Cycles EXRs are in Blender units; / 106.857 gives brume's
TIMEFORMAT="%U %S"     # bash's `time`: user and sys CPU seconds of brume
mkdir -p "$OUT/tex"
[[ -x "$BRUME" ]] || { echo "no brume binary at $BRUME (cargo build --release, or set BRUME_BIN)" >&2; exit 1; }
[[ -f "$LAN/lanterns_scene.py" ]] || { echo "no lanterns scene at $LAN (set PEERS)" >&2; exit 1; }
[[ -x "$PY" ]] || { echo "no python at $PY (bash ../shared/peers/setup.sh, or set PY)" >&2; exit 1; }
[[ $(wc -w <<< "$SEEDS") -ge 2 ]] || { echo "SEEDS needs two seeds" >&2; exit 1; }
log() { echo "[lanterns_vs_cycles] $*" >&2; }
log "OUT=$OUT; brume $("$BRUME" --version 2>/dev/null || echo '?') at $BRUME"

for scene in $SCENES; do
  case "$scene" in
    lanterns) fog=(); ref="$LAN/refs/lanterns_cycles_2048spp.exr"; bspp="$BRUME_SPP" ;;
    lanterns_fog) fog=(--fog); ref="$LAN/refs/lanterns_fog_cycles_1024spp.exr"; bspp="$FOG_BRUME_SPP" ;;
    *) echo "unknown scene $scene (lanterns | lanterns_fog)" >&2; exit 1 ;;
  esac
  runs="$OUT/${scene}_runs.jsonl"
  : > "$runs"
  # Cycles first, then brume, back to back.
  for spp in $CYCLES_SPP; do
    for seed in $SEEDS; do
      p="$OUT/cy_${scene}_${spp}_s$seed"
      if [[ "${SKIP_CYCLES:-0}" != 1 || ! -f "$p.json" ]]; then
        log "Cycles $scene $spp spp seed $seed"
        # through two_seed_error.py --cpu-time: the script as it is, plus render_cpu_s
        "$PY" "$ROOT/benches/two_seed_error.py" --cpu-time "$LAN/lanterns_scene.py" "${fog[@]}" --spp "$spp" \
          --seed "$seed" --threads "$THREADS" --textures "$OUT/tex" --out "$p" > "$p.log" 2>&1 \
          || { tail -n 20 "$p.log" >&2; exit 1; }
      fi
      "$PY" - "$p.json" "${p}_multilayer.exr" "$spp" "$seed" "$SCALE" >> "$runs" <<'PYEOF'
import json, sys
i = json.load(open(sys.argv[1]))
print(json.dumps({"renderer": "Cycles " + i["blender"], "group": "cycles", "spp": int(sys.argv[3]),
                  "seed": int(sys.argv[4]), "time_s": i["render_s"], "cpu_s": i.get("render_cpu_s"),
                  "exr": sys.argv[2], "scale": float(sys.argv[5])}))
PYEOF
    done
  done
  for ls in ${LIGHT_SAMPLERS:-default}; do
    if [[ "$ls" == default ]]; then flag=(); name="brume"; else flag=(--light-sampler "$ls"); name="brume, --light-sampler $ls"; fi
    for spp in $bspp; do
      for seed in $SEEDS; do
        p="$OUT/b_${scene}_${ls}_${spp}_s$seed"
        log "$name $scene $spp spp seed $seed"
        # CPU seconds (user + sys) of the whole process: load and BVH are ~0.1 s of it here
        { time "$BRUME" render "$LAN/$scene.glb" --width 320 --height 180 --spp "$spp" --threads "$THREADS" \
            --seed "$seed" --background "$BG" "${flag[@]}" -o "$p.exr" > "$p.log" 2>&1; } 2> "$p.cpu" \
          || { tail -n 20 "$p.log" >&2; exit 1; }
        line=$(grep '^rendered ' "$p.log" | tail -n 1)
        t=$(sed -E 's/.* spp in ([0-9.]+) s .*/\1/' <<< "$line")
        cpu=$(awk '{print $1 + $2}' "$p.cpu")
        echo "{\"renderer\": \"$name\", \"group\": \"brume_$ls\", \"spp\": $spp, \"seed\": $seed, \"time_s\": $t, \"cpu_s\": $cpu, \"exr\": \"$p.exr\", \"scale\": 1.0}" >> "$runs"
      done
    done
  done
  "$PY" - "$runs" "$ref" "$SCALE" "$OUT/${scene}_runs.json" <<'PYEOF'
import json, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
json.dump({"ref": sys.argv[2], "ref_scale": float(sys.argv[3]), "runs": runs},
          open(sys.argv[4], "w"), indent=1)
PYEOF
  echo
  echo "### $scene (320×180, $THREADS threads; Cycles reference $(basename "$ref"))"
  echo
  "$PY" "$ROOT/benches/two_seed_error.py" "$OUT/${scene}_runs.json"
done
