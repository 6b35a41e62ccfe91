#!/usr/bin/python3
"""Run time against error (issue 8): renders datasets with each integrator (midpoint, accurate, preintegrated
with table sizes 32, 128, 512) and early-termination threshold,
measures the render phase (minimum and median of --frames, thread CPU time, from --stats) and the error
against the oracle (max and RMS over all channels, from `tetscan diff --json`), prints JSON and plots time
against max error with the Pareto front marked.

  tools/bench_tradeoff.py --datasets bluntfin,spx --sizes 256,512 --frames 5 \
      --json out/tradeoff.json --plot docs/images/tradeoff.png

Datasets are looked up in ../shared/data (skipped with a message when it is absent). Each configuration
renders with one thread (--threads 1), so the times are per core.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

from bench_output import emit_json, pyplot

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "data")
DATASETS = {
    "bluntfin": "bluntfin/bluntfin_tets.vtk",
    "spx": "spx/SPX.OFF",
    "post": "vtkdata_post_small/post.vtk",
    "comb": "comb/comb_tets.vtk",
}
# (integrator, early-termination threshold): the production default is ("accurate", 1e-5).
CONFIGS = [("midpoint", 0.0), ("midpoint", 1e-2), ("accurate", 0.0), ("accurate", 1e-5), ("accurate", 1e-3),
           ("accurate", 1e-2), ("preintegrated:32", 1e-5), ("preintegrated:128", 1e-5), ("preintegrated:512", 1e-5)]
VIEW = ["--azimuth", "30", "--elevation", "20"]


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def diff(binary, a, b):
    out = subprocess.run([binary, "diff", a, b, "--json", "--fail", "1"], capture_output=True, text=True).stdout
    return json.loads(out)


def pareto(points):
    """Indices of the points not dominated in (time, error): no other is at least as fast and as accurate."""
    front = []
    for i, (t, e) in enumerate(points):
        if not any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for t2, e2 in points):
            front.append(i)
    return front


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--datasets", default="bluntfin,spx")
    ap.add_argument("--sizes", default="256,512")
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "tetscan"))
    ap.add_argument("--json")
    ap.add_argument("--plot")
    args = ap.parse_args()
    if not os.path.isdir(SHARED):
        print(f"bench_tradeoff: {SHARED} is absent; nothing to measure", file=sys.stderr)
        return 0
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.datasets.split(","):
            mesh = os.path.join(SHARED, DATASETS[name])
            for size in args.sizes.split(","):
                wh = f"{size}x{size}"
                oracle = os.path.join(tmp, f"{name}-{size}-oracle.exr")
                run([args.binary, "oracle", mesh, "-o", oracle, "--size", wh, "--quiet"] + VIEW)
                for integrator, threshold in CONFIGS:
                    cpu, wall = [], []
                    image = os.path.join(tmp, f"{name}-{size}-{integrator}-{threshold}.exr")
                    stats_path = os.path.join(tmp, "stats.json")
                    for _ in range(args.frames):
                        run([args.binary, "render", mesh, "-o", image, "--size", wh, "--quiet", "--threads", "1",
                             "--integrator", integrator, "--termination", str(threshold), "--stats",
                             stats_path] + VIEW)
                        rank = json.load(open(stats_path))["per_rank"][0]
                        cpu.append(rank["render_cpu_s"])
                        wall.append(rank["render_s"])
                    d = diff(args.binary, image, oracle)
                    row = {"dataset": name, "size": wh, "integrator": integrator, "termination": threshold,
                           # The minimum is what the plot uses: on a shared VM the noise (page faults,
                           # other processes) only ever adds time. The median is reported beside it.
                           "render_cpu_s": min(cpu), "render_cpu_s_median": statistics.median(cpu),
                           "render_wall_s": statistics.median(wall), "fragments": rank["fragments"],
                           "fragments_per_s_per_core": rank["fragments"] / min(cpu),
                           "max_error": d.get("max_error"), "rms_error": d.get("rms_error")}
                    results.append(row)
                    print(json.dumps(row), file=sys.stderr)
    out = {"view": " ".join(VIEW), "frames": args.frames, "results": results}
    emit_json(out, args.json)
    if args.plot:
        plt = pyplot()
        groups = sorted({(r["dataset"], r["size"]) for r in results})
        fig, axes = plt.subplots(1, len(groups), figsize=(5 * len(groups), 4.2), squeeze=False)
        for ax, (name, wh) in zip(axes[0], groups):
            rows = [r for r in results if r["dataset"] == name and r["size"] == wh]
            pts = [(r["render_cpu_s"], max(r["max_error"], 1e-9)) for r in rows]
            front = set(pareto(pts))
            for k, (r, (t, e)) in enumerate(zip(rows, pts)):
                marker = {"accurate": "o", "midpoint": "s"}.get(r["integrator"], "^")
                ax.scatter(t, e, marker=marker,
                           color="tab:red" if k in front else "tab:gray", zorder=3)
                ax.annotate(f'{r["integrator"]}\nterm {r["termination"]:g}', (t, e), fontsize=7,
                            textcoords="offset points", xytext=(4, 4))
            fx = sorted((pts[k] for k in front))
            ax.plot([p[0] for p in fx], [p[1] for p in fx], color="tab:red", lw=1, label="Pareto front")
            ax.axhline(1e-4, color="tab:blue", ls="--", lw=0.8, label="1e-4 (SPEC: accurate)")
            ax.set_yscale("log")
            ax.set_xlabel("render CPU s per frame (one thread, best of frames)")
            ax.set_ylabel("max error against the oracle")
            ax.set_title(f"{name} {wh}")
            ax.legend(fontsize=7)
        fig.tight_layout()
        os.makedirs(os.path.dirname(os.path.abspath(args.plot)), exist_ok=True)
        fig.savefig(args.plot, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
