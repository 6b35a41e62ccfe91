#!/usr/bin/python3
"""Wall time of whole `tetscan` processes, start-up included: what a user or a script waits for.

Runs each command --runs times per binary (binaries alternated, so that the VM's drifts hit both alike),
prints JSON with every time and the medians, and draws a bar chart. The commands: `--help` (start-up
alone), `info` on a small mesh, `validate` on the default scene, and `render` of the default scene at
64x48 to PNG (the image module loaded at the write) and, when given --mesh, a render of that mesh.

  tools/bench_startup.py --bin build/src/cli/tetscan --bin /tmp/old-tetscan --runs 7 \
      --mesh ../shared/data/bluntfin/bluntfin_tets.vtk --json out/bench-startup.json --plot out/bench-startup.png
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

from bench_output import emit_json, pyplot

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def commands(mesh, out_dir):
    scene = os.path.join(ROOT, "data", "default-scene.vtk")
    small = os.path.join(ROOT, "tests", "data", "vtk", "two_tets_ascii.vtk")
    cmds = {
        "help": ["--help"],
        "info": ["info", small],
        "validate": ["validate", scene],
        "render-default-64x48": ["render", scene, "--size", "64x48", "--quiet", "-o", os.path.join(out_dir, "d.png")],
    }
    if mesh:
        cmds["render-mesh-512"] = ["render", mesh, "--size", "512x512", "--threads", "1", "--quiet", "-o",
                                   os.path.join(out_dir, "m.png")]
    return cmds


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", action="append", help="tetscan executable (repeat to compare; default build/)")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--mesh", help="also time a 512x512 one-thread render of this mesh")
    ap.add_argument("--json", help="write the JSON here too")
    ap.add_argument("--plot", help="bar chart (PNG) of the medians")
    args = ap.parse_args()
    binaries = args.bin or [os.path.join(ROOT, "build", "src", "cli", "tetscan")]
    for b in binaries:
        if not os.access(b, os.X_OK):
            sys.exit(f"bench_startup.py: {b} is not an executable")
    if args.runs < 1:
        sys.exit("bench_startup.py: --runs must be at least 1")
    with tempfile.TemporaryDirectory() as tmp:
        cmds = commands(args.mesh, tmp)
        times = {b: {name: [] for name in cmds} for b in binaries}
        for _ in range(args.runs):
            for name, argv in cmds.items():
                for b in binaries:
                    t0 = time.perf_counter()
                    subprocess.run([b] + argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                    times[b][name].append(time.perf_counter() - t0)
    result = {"runs": args.runs, "commands": {k: " ".join(v) for k, v in cmds.items()},
              "binaries": {b: {name: {"median_s": statistics.median(t), "times_s": t} for name, t in per.items()}
                           for b, per in times.items()}}
    emit_json(result, args.json)
    if args.plot:
        plt = pyplot()
        names = list(cmds)
        fig, ax = plt.subplots(figsize=(8, 4))
        width = 0.8 / len(binaries)
        for k, b in enumerate(binaries):
            ax.bar([i + k * width for i in range(len(names))], [result["binaries"][b][n]["median_s"] for n in names],
                   width, label=b)
        ax.set_xticks([i + 0.4 - width / 2 for i in range(len(names))])
        ax.set_xticklabels(names, rotation=15)
        ax.set_ylabel("wall time per process, median (s)")
        ax.set_title(f"tetscan processes, start-up included ({args.runs} runs each)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        os.makedirs(os.path.dirname(os.path.abspath(args.plot)), exist_ok=True)
        fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
