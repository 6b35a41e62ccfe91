#!/usr/bin/python3
"""Alternates two bench_frame binaries (an old and a new build) on one mesh and view, and prints JSON.

On a shared VM the machine's speed moves by 1.5x within minutes, so two builds timed one after the other can
differ by more than the change between them. This runs A then B, ROUNDS times, each a short bench_frame process
(--frames 3 by default), and reports for each binary the minimum of the row loop's per-process minima (the slow
phases of the machine cannot lower it) and their median, with every run kept. The image checksums of both must
agree (a change that alters the image is not a timing question).

    tools/bench_ab.py OLD/tools/bench_frame NEW/tools/bench_frame ../shared/data/bluntfin/bluntfin_tets.vtk \\
        --rounds 10 -- --azimuth 30 --elevation 20 --zoom 1.2

Arguments after `--` go to bench_frame. With --plot PNG, draws each round's pair.
"""
import argparse
import json
import statistics
import subprocess
import sys


def run(binary, mesh, frames, extra):
    out = subprocess.run([binary, mesh, "--frames", str(frames)] + extra, check=True, capture_output=True, text=True)
    d = json.loads(out.stdout)
    return d["row_loop_cpu_s"]["min"], d["setup_cpu_s"]["min"], d["image_fnv1a"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("a", help="bench_frame binary A (the old build)")
    ap.add_argument("b", help="bench_frame binary B (the new build)")
    ap.add_argument("mesh")
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--plot", help="PNG of each round's row loop, A against B")
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    args = ap.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    args.extra = extra  # bench_frame's options
    rows = {"a": [], "b": []}
    checksums = {"a": set(), "b": set()}
    for _ in range(args.rounds):
        for key in ("a", "b"):
            row, setup, fnv = run(getattr(args, key), args.mesh, args.frames, args.extra)
            rows[key].append({"row_loop_cpu_s": row, "setup_cpu_s": setup})
            checksums[key].add(fnv)
    result = {"mesh": args.mesh, "bench_frame_options": args.extra, "rounds": args.rounds, "frames": args.frames,
              "same_image": checksums["a"] == checksums["b"] and len(checksums["a"]) == 1,
              "image_fnv1a": sorted(checksums["a"] | checksums["b"])}
    for key in ("a", "b"):
        values = [r["row_loop_cpu_s"] for r in rows[key]]
        result[key] = {"binary": getattr(args, key), "row_loop_cpu_s_min": min(values),
                       "row_loop_cpu_s_median": statistics.median(values), "runs": rows[key]}
    a, b = (result[k]["row_loop_cpu_s_median"] for k in ("a", "b"))
    result["b_lower_in_rounds"] = sum(1 for x, y in zip(rows["a"], rows["b"]) if y["row_loop_cpu_s"] < x["row_loop_cpu_s"])
    result["median_ratio_b_over_a"] = b / a
    print(json.dumps(result, indent=2))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for key, label in (("a", "A " + args.a), ("b", "B " + args.b)):
            ax.plot(range(1, args.rounds + 1), [r["row_loop_cpu_s"] for r in rows[key]], "o-", label=label)
        ax.set_xlabel("round (A then B)")
        ax.set_ylabel("row loop CPU s (min of %d frames)" % args.frames)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
    if not result["same_image"]:
        print("bench_ab: the two builds render different images", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
