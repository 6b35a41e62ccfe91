#!/usr/bin/python3
"""Alternates two bench_frame binaries (an old and a new build) on one mesh and view, and prints JSON.

On a shared VM the machine's speed moves by 1.5x within minutes, so two builds timed one after the other can
differ by more than the change between them. This runs A then B, ROUNDS times, each a short bench_frame process
(--frames 3 by default), and reports for each binary the minimum of the row loop's per-process minima (the slow
phases of the machine cannot lower it) and their median, with every run kept. The image checksums of both must
agree (a change that alters the image is not a timing question).

    tools/bench_ab.py OLD/tools/bench_frame NEW/tools/bench_frame ../shared/data/bluntfin/bluntfin_tets.vtk \\
        --rounds 10 -- --azimuth 30 --elevation 20 --zoom 1.2

Arguments after `--` go to bench_frame. With --plot PNG, draws each round's pair. --metric render_wall_s compares
the render's wall time instead of the row loop's CPU time (for `-- --threads 2`: with several threads the wall time
is what idle threads lengthen, and CPU time sums over them).
"""
import argparse
import json
import statistics
import subprocess
import sys


def run(binary, mesh, frames, extra, metric):
    out = subprocess.run([binary, mesh, "--frames", str(frames)] + extra, check=True, capture_output=True, text=True)
    d = json.loads(out.stdout)
    return d[metric]["min"], d["setup_cpu_s"]["min"], d["image_fnv1a"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("a", help="bench_frame binary A (the old build)")
    ap.add_argument("b", help="bench_frame binary B (the new build)")
    ap.add_argument("mesh")
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--plot", help="PNG of each round's row loop, A against B")
    ap.add_argument("--metric", choices=["row_loop_cpu_s", "setup_cpu_s", "render_wall_s"], default="row_loop_cpu_s",
                    help="bench_frame's figure compared (each process's minimum over its frames)")
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    args = ap.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    args.extra = extra  # bench_frame's options
    rows = {"a": [], "b": []}
    checksums = {"a": set(), "b": set()}
    for _ in range(args.rounds):
        for key in ("a", "b"):
            value, setup, fnv = run(getattr(args, key), args.mesh, args.frames, args.extra, args.metric)
            rows[key].append({args.metric: value, "setup_cpu_s": setup})
            checksums[key].add(fnv)
    m = args.metric
    result = {"mesh": args.mesh, "bench_frame_options": args.extra, "rounds": args.rounds, "frames": args.frames,
              "metric": m,
              "same_image": checksums["a"] == checksums["b"] and len(checksums["a"]) == 1,
              "image_fnv1a": sorted(checksums["a"] | checksums["b"])}
    for key in ("a", "b"):
        values = [r[m] for r in rows[key]]
        result[key] = {"binary": getattr(args, key), m + "_min": min(values), m + "_median": statistics.median(values),
                       "runs": rows[key]}
    a, b = (result[k][m + "_median"] for k in ("a", "b"))
    result["b_lower_in_rounds"] = sum(1 for x, y in zip(rows["a"], rows["b"]) if y[m] < x[m])
    result["median_ratio_b_over_a"] = b / a
    print(json.dumps(result, indent=2))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for key, label in (("a", "A " + args.a), ("b", "B " + args.b)):
            ax.plot(range(1, args.rounds + 1), [r[m] for r in rows[key]], "o-", label=label)
        ax.set_xlabel("round (A then B)")
        ax.set_ylabel("%s (min of %d frames)" % ("row loop CPU s" if m == "row_loop_cpu_s" else "render wall s", args.frames))
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
    if not result["same_image"]:
        print("bench_ab: the two builds render different images", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
