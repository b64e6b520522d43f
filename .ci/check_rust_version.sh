#!/usr/bin/env bash
# Cargo.toml's rust-version must equal the newest rust-version that a locked dependency
# of the build declares (issue 13: 1.85 was claimed while bevy_ecs 0.20 needs 1.95).
# Reads `cargo metadata --locked` (the resolve graph: only packages the build uses).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo metadata --format-version 1 --locked | python3 -c '
import json, sys
m = json.load(sys.stdin)
pk = {p["id"]: p for p in m["packages"]}
used = {n["id"] for n in m["resolve"]["nodes"]}
root = m["resolve"]["root"]
def key(v): return tuple(int(x) for x in v.split("."))
deps = [(pk[i]["rust_version"], pk[i]["name"]) for i in used if i != root and pk[i].get("rust_version")]
need = max(deps, key=lambda t: key(t[0]))
ours = pk[root].get("rust_version") or "(none)"
print(f"rust-version: Cargo.toml {ours}; newest needed by a locked dependency {need[0]} ({need[1]})")
norm = lambda v: key(v) + (0,) * (3 - len(key(v)))
sys.exit(0 if ours != "(none)" and norm(ours) == norm(need[0]) else 1)
'
