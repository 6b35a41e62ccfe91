#!/usr/bin/python3
"""Benchmark one-rank rendering on a dataset from named views, against VTK's
vtkUnstructuredGridVolumeRayCastMapper in the same run when python3-vtk9 and xvfb-run are installed.

Prints JSON (per view and thread count (--threads 1,2): median frame time of the render phase and of all
the camera-dependent phases (per_view_s: estimate, partition, exchange, render, gather), fragments,
fragments per second (wall) and per core (CPU time summed over threads), phases, VTK's median frame time
and both ratios) and draws a bar chart.

  tools/bench_render.py ../shared/data/bluntfin/bluntfin_tets.vtk --size 512x512 --frames 3 \
      --integrator accurate --json out/bench-bluntfin.json --plot out/bench-bluntfin.png
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

from bench_output import emit_json, pyplot

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The phases that depend on the camera (SPEC section 6): what a new view costs once the mesh is read and
# prepared (face table, render triangles, culling by opacity) and before the image is written. VTK's warm
# frames (its structures built by the first) are compared with this as well as with the render phase.
PER_VIEW_PHASES = ("distribute", "estimate", "partition", "exchange", "render", "gather")


def per_view_seconds(stats):
    return sum(stats["phases_s"][p] for p in PER_VIEW_PHASES)


# Named views around the auto-framed bounding box: (azimuth, elevation, zoom) as `tetscan render` takes them.
VIEWS = {"front": (0, 0, 1), "oblique": (30, 20, 1.2), "side": (90, 10, 1), "close": (20, 10, 2.5)}


def run_tetscan(binary, mesh, view, args, stats_path, image_path, threads):
    az, el, zoom = VIEWS[view]
    cmd = [binary, "render", mesh, "-o", image_path, "--size", args.size, "--azimuth", str(az),
           "--elevation", str(el), "--zoom", str(zoom), "--integrator", args.integrator, "--stats", stats_path,
           "--quiet", "--threads", str(threads)]
    if args.tf:
        cmd += ["--tf", args.tf]
    if args.field:
        cmd += ["--field", args.field]
    subprocess.run(cmd, check=True)
    return json.load(open(stats_path))


def vtk_available():
    if shutil.which("xvfb-run") is None:
        return False
    return subprocess.run([sys.executable, "-c", "import vtk"], capture_output=True).returncode == 0


def run_vtk(mesh, stats_path, frames, image_path):
    cmd = ["xvfb-run", "-a", sys.executable, os.path.join(ROOT, "tools", "vtk_raycast.py"), mesh, stats_path,
           "--frames", str(frames), "--out", image_path]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("--views", default="front,oblique,side")
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--integrator", default="accurate")
    ap.add_argument("--tf")
    ap.add_argument("--field")
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "tetscan"))
    ap.add_argument("--threads", default="1,2", help="thread counts of the one tetscan rank to measure")
    ap.add_argument("--no-vtk", action="store_true")
    ap.add_argument("--json")
    ap.add_argument("--plot")
    args = ap.parse_args()

    use_vtk = not args.no_vtk and vtk_available() and args.mesh.endswith(".vtk")
    if not args.no_vtk and not use_vtk:
        # Say why the comparison is missing: a JSON without it is easy to mistake for a complete run.
        why = ("the mesh is not a legacy .vtk file" if not args.mesh.endswith(".vtk") else
               f"xvfb-run or the vtk module for {sys.executable} is missing (python3-vtk9 and xvfb are for "
               "/usr/bin/python3; tools/setup installs them)")
        print(f"bench_render: not comparing with VTK: {why}", file=sys.stderr)
    tmp = tempfile.mkdtemp(prefix="tetscan-bench-")
    results = []
    thread_counts = [int(t) for t in args.threads.split(",")]
    for view in args.views.split(","):
        entry = {"view": view, "azimuth_elevation_zoom": VIEWS[view], "by_threads": []}
        for threads in thread_counts:
            runs = []
            for k in range(args.frames):
                stats_path = os.path.join(tmp, f"{view}-{threads}-{k}.json")
                runs.append(run_tetscan(args.binary, args.mesh, view, args, stats_path,
                                        os.path.join(tmp, f"{view}.png"), threads))
            render_s = statistics.median(r["phases_s"]["render"] for r in runs)
            per_view_s = statistics.median(per_view_seconds(r) for r in runs)
            cpu_s = statistics.median(r["per_rank"][0]["render_cpu_s"] for r in runs)
            fragments = runs[0]["per_rank"][0]["fragments"]
            entry["fragments"] = fragments
            entry["pixels"] = runs[0]["per_rank"][0]["pixels"]
            entry["by_threads"].append({
                "threads": threads, "render_s_median": render_s, "render_cpu_s_median": cpu_s,
                # Every frame and the best: on a shared VM the spread is up to 1.5x between frames.
                "render_s_frames": [r["phases_s"]["render"] for r in runs],
                "render_s_min": min(r["phases_s"]["render"] for r in runs),
                "total_s_median": statistics.median(r["phases_s"]["total"] for r in runs),
                "per_view_s_median": per_view_s,
                "fragments_per_second": fragments / render_s if render_s > 0 else 0,
                # CPU time summed over the threads: the work rate of one core.
                "fragments_per_second_per_core": fragments / cpu_s if cpu_s > 0 else 0,
                "phases_s": runs[len(runs) // 2]["phases_s"]})
        if use_vtk:
            # The camera and transfer function tetscan used (its --stats "scene"), same size, in this run.
            v = run_vtk(args.mesh, os.path.join(tmp, f"{view}-{thread_counts[0]}-0.json"), args.frames,
                        os.path.join(tmp, f"{view}-vtk.png"))
            entry["vtk"] = v
            for b in entry["by_threads"]:
                b["speedup_vs_vtk"] = v["median_s"] / b["render_s_median"] if b["render_s_median"] > 0 else None
                b["speedup_vs_vtk_best"] = min(v["frames_s"]) / b["render_s_min"] if b["render_s_min"] > 0 else None
                # VTK's warm frame redoes everything that depends on the camera; so do these phases.
                b["speedup_vs_vtk_per_view"] = v["median_s"] / b["per_view_s_median"] if b["per_view_s_median"] > 0 else None
        results.append(entry)
        print(json.dumps(entry), file=sys.stderr)
    report = {"mesh": args.mesh, "size": args.size, "integrator": args.integrator, "frames": args.frames,
              "vtk_compared": use_vtk, "cores": os.cpu_count(), "views": results}
    emit_json(report, args.json)
    if args.plot:
        plt = pyplot()
        names = [r["view"] for r in results]
        fig, ax = plt.subplots(figsize=(7, 3.8))
        xs = range(len(names))
        bars = len(thread_counts) + (1 if use_vtk else 0)
        width = 0.8 / bars
        for k, threads in enumerate(thread_counts):
            ax.bar([x - 0.4 + width * (k + 0.5) for x in xs], [r["by_threads"][k]["render_s_median"] for r in results],
                   width, label=f"tetscan, 1 rank, {threads} thread{'s' if threads > 1 else ''}")
        if use_vtk:
            ax.bar([x - 0.4 + width * (bars - 0.5) for x in xs], [r["vtk"]["median_s"] for r in results], width,
                   label="VTK UG ray cast mapper (all cores)")
        ax.set_xticks(list(xs))
        ax.set_xticklabels(names)
        ax.set_ylabel("render time per frame [s]")
        ax.set_title(f"{os.path.basename(args.mesh)} {args.size} {args.integrator}")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)


if __name__ == "__main__":
    main()
