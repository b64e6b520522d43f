#!/usr/bin/env bash
# The tests that need the shared assets (../shared, or $BRUME_SHARED_DIR). They are
# #[ignore]d so that `cargo test --release` lists them as "ignored" (never "ok") where the
# assets are absent; this runs exactly them. A missing asset is then a failure.
# Only these test binaries: other #[ignore]d tests (fixture regeneration, reports) are not
# part of it.
set -euo pipefail
cd "$(dirname "$0")/.."
shared=${BRUME_SHARED_DIR:-../shared}
if [ ! -d "$shared/assets" ]; then
  echo "no shared assets at $shared/assets (set BRUME_SHARED_DIR)" >&2
  exit 1
fi
export BRUME_SHARED_DIR=$(cd "$shared" && pwd)
cargo test --release \
  --test scene_loading --test scene_media --test scene_sky --test gltf_fidelity \
  --test heightfield --test peers --test bare_assets \
  -- --ignored "$@"
