#!/usr/bin/env bash
# Render every .gltf/.glb/.obj under the given folder at a tiny size. Fails on a crash,
# a panic, a non-zero exit that is not a clear "unsupported" error, or a NaN/Inf/negative
# pixel in the linear EXR. Prints a table of what happened to each file, and under each
# file the features `brume info` finds in it (extensions, texture transforms, UV sets,
# vertex colours, instancing, cameras, lights, emission units...). `brume info` failing on
# a file that renders is a failure too. Files whose nodes share meshes (instanced by
# default) are rendered a second time with `--instancing off` (every copy flattened) and
# must pass the same pixel check.
set -uo pipefail
root=${1:?usage: conformance.sh ASSET_DIR}
bin=${BRUME_BIN:-target/release/brume}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail=0; ok=0; unsupported=0
while IFS= read -r -d '' f; do
  log="$out/log.txt"
  rm -f "$out/img.exr" "$out/img.png"
  if timeout 300 "$bin" render "$f" --width 32 --height 24 --spp 2 -q \
        -o "$out/img.png" --exr "$out/img.exr" >"$log" 2>&1; then
    if ! "$bin" stats "$out/img.exr" --require-finite >>"$log" 2>&1; then
      echo "FAIL (bad pixels)  $f"; sed 's/^/    /' "$log"; fail=$((fail+1)); continue
    fi
    if ! "$bin" info "$f" >"$out/info.txt" 2>&1; then
      echo "FAIL (info)        $f"; sed 's/^/    /' "$out/info.txt"; fail=$((fail+1)); continue
    fi
    if grep -qE '^meshes: ([0-9]+) placements of ([0-9]+) meshes' "$out/info.txt" &&
       awk '/^meshes: /{ exit !($2 > $5) }' "$out/info.txt"; then
      if ! timeout 300 "$bin" render "$f" --width 32 --height 24 --spp 2 -q --instancing off \
            -o "$out/inst.png" --exr "$out/inst.exr" >"$log" 2>&1 ||
         ! "$bin" stats "$out/inst.exr" --require-finite >>"$log" 2>&1; then
        echo "FAIL (flattened)   $f"; sed 's/^/    /' "$log"; fail=$((fail+1)); continue
      fi
      echo "ok (+ flattened)   $f"
    else
      echo "ok                 $f"
    fi
    ok=$((ok+1))
    grep -E '^(features of|extensions|emissive units|instancing)' "$out/info.txt" | sed 's/^/    /'
  else
    rc=$?
    if grep -q "panicked" "$log" || [ $rc -gt 1 ]; then
      echo "FAIL (crash rc=$rc) $f"; sed 's/^/    /' "$log"; fail=$((fail+1))
    elif grep -qi "unsupported" "$log"; then
      echo "unsupported        $f: $(head -n1 "$log")"; unsupported=$((unsupported+1))
    else
      echo "FAIL (error)       $f"; sed 's/^/    /' "$log"; fail=$((fail+1))
    fi
  fi
done < <(find "$root" -type f \( -iname '*.gltf' -o -iname '*.glb' -o -iname '*.obj' \) -print0 | sort -z)
echo "conformance: $ok ok, $unsupported unsupported, $fail failed"
[ "$fail" -eq 0 ]
