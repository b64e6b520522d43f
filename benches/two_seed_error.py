"""Noise metrics and the equal-error time for benches/lanterns_vs_cycles.sh.

    python two_seed_error.py RUNS.json
    python two_seed_error.py --cpu-time SCRIPT.py ARGS...   # run lanterns_scene.py, add render_cpu_s

The second form runs the Cycles script in this interpreter and adds to its PREFIX.json the
process CPU seconds (all threads) spent between the script's two time.perf_counter() calls
around bpy.ops.render.render, next to the wall-clock render_s the script itself writes.

RUNS.json (written by the bench script):
    {"ref": "REF.exr", "ref_scale": 106.857,
     "runs": [{"renderer": "Cycles 5.2.3", "group": "cycles", "spp": 64, "seed": 1,
               "time_s": 9.1, "cpu_s": 17.8, "exr": "A.exr", "scale": 106.857}, ...]}
Runs that share (renderer, group, spp) form one row; its first two seeds are a pair.
`scale` divides the image (Cycles EXRs are in Blender units: / 106.857 for brume's). A
Cycles multilayer EXR is read through its Combined layer.

Metrics (luminance Y = 0.212671 R + 0.715160 G + 0.072169 B):
* two-seed rel. RMSE: A and B are independent renders at the same spp, so for an unbiased
  renderer E|A - B|^2 = 2 Var, and the noise of one render is
  sqrt(mean((Y_A - Y_B)^2) / 2) / mean(Y) (mean(Y) over both). No converged image needed,
  so the two renderers' different means do not enter.
* 8x8 blocks: the same on the means of 8x8-pixel blocks (the image is cropped to a
  multiple of 8).
* worst 0.1 %: the share of sum((Y_A - Y_B)^2) in the 0.1 % of pixels with the largest
  difference (fireflies show up here).
* vs reference (information only): rel. RMSE of seed A against the Cycles reference
  (divided by ref_scale), per pixel and on 8x8 blocks, and the ratio of mean luminances.
  It includes the reference's own noise and, for brume, the mean difference.

Equal-error time: Cycles' first (lowest-spp) row is the target error e_c at time t_c (mean
of its two seeds' render times). For each other group, its rows in spp order give an
error-time curve (t = mean time of the pair); the time at e_c is interpolated log-log
between the two measured points around the first crossing (exact when error ~ 1/sqrt(t));
outside the measured range it is extrapolated from the nearest point with error ~ 1/sqrt(t)
(marked *). It is computed twice: with wall-clock render seconds (`time_s`) and with CPU
seconds (`cpu_s`, all threads), which move far less when other jobs share the machine.
"""
import json
import math
import os
import sys

import numpy as np

LUM = np.array([0.212671, 0.715160, 0.072169])
BLOCK = 8
WORST = 0.001


def read_rgb(path):
    import OpenEXR
    with OpenEXR.File(str(path)) as f:
        chans = {}
        for p in f.parts:
            chans.update(p.channels)
    for k in ("RGB", "RGBA"):
        if k in chans:
            return np.asarray(chans[k].pixels, dtype=np.float64)[..., :3]
    # Cycles multilayer: "<ViewLayer>.Combined" (R,G,B(,A) grouped by OpenEXR)
    for k, v in chans.items():
        if k.split(".")[-1] == "Combined" or k.endswith(".Combined"):
            return np.asarray(v.pixels, dtype=np.float64)[..., :3]
    if all(c in chans for c in "RGB"):
        return np.stack([np.asarray(chans[c].pixels, dtype=np.float64) for c in "RGB"], axis=-1)
    raise SystemExit("%s: no RGB or Combined channels (have %s)" % (path, sorted(chans)))


def lum(path, scale):
    return read_rgb(path) @ LUM / scale


def blocks(y):
    h, w = (y.shape[0] // BLOCK) * BLOCK, (y.shape[1] // BLOCK) * BLOCK
    return y[:h, :w].reshape(h // BLOCK, BLOCK, w // BLOCK, BLOCK).mean(axis=(1, 3))


def two_seed(ya, yb):
    m = 0.5 * (ya.mean() + yb.mean())
    d2 = (ya - yb) ** 2
    k = max(1, int(round(WORST * d2.size)))
    worst = np.sort(d2.ravel())[-k:].sum() / max(d2.sum(), 1e-300)
    ba, bb = blocks(ya), blocks(yb)
    return {
        "err": math.sqrt(d2.mean() / 2) / m,
        "err_block": math.sqrt(((ba - bb) ** 2).mean() / 2) / m,
        "worst_share": worst,
    }


def vs_ref(y, yr):
    m = yr.mean()
    return {
        "ref_err": math.sqrt(((y - yr) ** 2).mean()) / m,
        "ref_err_block": math.sqrt(((blocks(y) - blocks(yr)) ** 2).mean()) / m,
        "mean_ratio": y.mean() / m,
    }


def time_at(points, target):
    """points: [(t, e)] sorted by t. The time at which error reaches target."""
    pts = [(t, e) for t, e in points if t > 0 and e > 0]
    if not pts:
        return None, ""
    if pts[0][1] <= target:  # already below at the first point: back along 1/sqrt(t)
        t, e = pts[0]
        return t * (e / target) ** 2, "extrapolated"
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e0 >= target >= e1 and e0 != e1:
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0))), ""
    t, e = pts[-1]  # never reached: forward along 1/sqrt(t) from the last point
    return t * (e / target) ** 2, "extrapolated"


def main(path):
    cfg = json.load(open(path))
    yref = lum(cfg["ref"], cfg.get("ref_scale", 1.0)) if cfg.get("ref") else None
    rows = {}
    for r in cfg["runs"]:
        rows.setdefault((r["renderer"], r["group"], r["spp"]), []).append(r)
    out = []
    for (name, group, spp), rs in rows.items():
        rs.sort(key=lambda r: r["seed"])
        cpu = [r["cpu_s"] for r in rs[:2] if r.get("cpu_s") is not None]
        row = {"renderer": name, "group": group, "spp": spp, "seeds": [r["seed"] for r in rs[:2]],
               "time_s": float(np.mean([r["time_s"] for r in rs[:2]])),
               "cpu_s": float(np.mean(cpu)) if len(cpu) == len(rs[:2]) else None}
        ya = lum(rs[0]["exr"], rs[0].get("scale", 1.0))
        if len(rs) >= 2:
            row.update(two_seed(ya, lum(rs[1]["exr"], rs[1].get("scale", 1.0))))
        if yref is not None:
            row.update(vs_ref(ya, yref))
        out.append(row)

    def f(x, fmt="%.3f"):
        return "–" if x is None else fmt % x

    print("| renderer | spp | render s | CPU s | two-seed rel. RMSE | 8×8 blocks | worst 0.1 % share "
          "| vs Cycles ref (seed A) | vs ref, 8×8 | mean Y / ref |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in out:
        print("| %s | %d | %.2f | %s | %s | %s | %s | %s | %s | %s |" % (
            r["renderer"], r["spp"], r["time_s"], f(r["cpu_s"], "%.2f"), f(r.get("err")),
            f(r.get("err_block"), "%.4f"), f(100 * r["worst_share"] if "worst_share" in r else None, "%.0f %%"),
            f(r.get("ref_err")), f(r.get("ref_err_block"), "%.4f"), f(r.get("mean_ratio"))))
    cyc = sorted([r for r in out if r["group"] == "cycles" and "err" in r], key=lambda r: r["spp"])
    if not cyc:
        return
    c = cyc[0]
    print()
    print("Equal-error time at Cycles' %d-spp two-seed error (%.3f per pixel, %.4f on 8×8 blocks; "
          "Cycles %.2f s wall, %s s CPU):" % (c["spp"], c["err"], c["err_block"], c["time_s"], f(c["cpu_s"], "%.2f")))
    print()
    print("| brume run | wall s at Cycles' error | **ratio to Cycles** | CPU s | ratio (CPU) "
          "| 8×8 blocks: wall s | ratio | ratio (CPU) | error 128 → 256 spp |")
    print("|---|---|---|---|---|---|---|---|---|")
    groups = []
    for r in out:
        if r["group"] != "cycles" and r["group"] not in groups:
            groups.append(r["group"])

    def at(rs, tkey, ekey, target, ref_t):
        if ref_t is None or any(r[tkey] is None for r in rs):
            return "–", "–"
        t, note = time_at([(r[tkey], r[ekey]) for r in rs], target)
        if t is None:
            return "–", "–"
        mark = "\\*" if note else ""
        return "%.2f%s" % (t, mark), "%.2f×%s" % (t / ref_t, mark)

    extrapolated = False
    for g in groups:
        rs = sorted([r for r in out if r["group"] == g and "err" in r], key=lambda r: r["spp"])
        if not rs:
            continue
        tw, rw = at(rs, "time_s", "err", c["err"], c["time_s"])
        tc, rc = at(rs, "cpu_s", "err", c["err"], c["cpu_s"])
        tbw, rbw = at(rs, "time_s", "err_block", c["err_block"], c["time_s"])
        _, rbc = at(rs, "cpu_s", "err_block", c["err_block"], c["cpu_s"])
        extrapolated |= "\\*" in tw + tc + tbw + rbc
        by = {r["spp"]: r for r in rs}
        if 128 in by and 256 in by:
            e0, e1 = by[128]["err"], by[256]["err"]
            fall = "%.3f → %.3f (×%.2f; 1/√2 = 0.71): %s" % (e0, e1, e1 / e0, "falls" if e1 < e0 else "**rises**")
        else:
            fall = "–"
        print("| %s | %s | **%s** | %s | %s | %s | %s | %s | %s |" % (
            rs[0]["renderer"], tw, rw, tc, rc, tbw, rbw, rbc, fall))
    if extrapolated:
        print()
        print("\\* extrapolated beyond brume's measured points along error ∝ 1/√t.")


def run_with_cpu_time(script, args):
    import runpy
    import time
    calls, wall, here = [], time.perf_counter, os.path.abspath(script)

    def counter():  # wall clock as before; note the CPU time at the script's own calls
        t = wall()
        if os.path.abspath(sys._getframe(1).f_code.co_filename) == here:
            calls.append((t, time.process_time()))
        return t

    time.perf_counter = counter
    sys.argv = [script] + args
    try:
        runpy.run_path(script, run_name="__main__")
    finally:
        time.perf_counter = wall
    out = args[args.index("--out") + 1] + ".json" if "--out" in args else None
    if out and len(calls) >= 2:
        info = json.load(open(out))
        info["render_cpu_s"] = round(calls[-1][1] - calls[-2][1], 3)
        json.dump(info, open(out, "w"), indent=1)
        print("CPU", json.dumps(info))


if __name__ == "__main__":
    if sys.argv[1] == "--cpu-time":
        run_with_cpu_time(sys.argv[2], sys.argv[3:])
    else:
        main(sys.argv[1])
