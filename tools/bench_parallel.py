#!/usr/bin/python3
"""Figures 3 and 4 of the paper (Gokce & Aykanat, section 4) for tetscan's MPI renderer.

Renders Blunt Fin (381,548 faces, close to the paper's 409,600 triangles) at 256x256 and 512x512 from three
views with `mpirun -np P tetscan render --scheme S --stats`, P = 1..16, both schemes, and averages the
times over the views as the paper does. Writes JSON and two PNG plots:

  Figure 3: speed-up of the rendering phase and of the total parallel time, per scheme and size.
  Figure 4: load balance 100 (1 - (t_max - t_min) / t_max) from estimated (Eq. 1) and actual render times.

On a machine with fewer cores than ranks the wall clock measures the scheduler, not the algorithm, so:
  - a rank's render time is its thread CPU time (`render_cpu_s`); the rendering phase on P dedicated
    processors lasts as long as the slowest rank: speed-up = T_render(1) / max_r render_cpu_s(r);
  - the other phases (distribute, estimate, partition, exchange, gather) count the slowest rank's thread
    CPU time of each (`phases_cpu_s`; waits in agreements sleep, so they add little);
  - total = those phases + the rendering phase (reading the file, on rank 0 only, is excluded, as the
    paper's step list starts from distributed data).

  tools/bench_parallel.py --binary build/src/cli/tetscan --out-dir docs/parallel
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MESH = os.path.join(os.path.dirname(ROOT), "shared", "data", "bluntfin", "bluntfin_tets.vtk")
VIEWS = [(0, 0, 1.0), (40, 25, 1.3), (100, -15, 1.0)]  # azimuth, elevation, zoom
OVERHEAD_PHASES = ("distribute", "estimate", "partition", "exchange", "gather")


def run(binary, mesh, ranks, scheme, size, view, tmp):
    az, el, zoom = view
    stats = os.path.join(tmp, "stats.json")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), binary, "render", mesh, "-o",
           os.path.join(tmp, "frame.exr"), "--size", size, "--azimuth", str(az), "--elevation", str(el),
           "--zoom", str(zoom), "--scheme", scheme, "--stats", stats, "--quiet"]
    subprocess.run(cmd, check=True, env=env, timeout=1800)
    with open(stats) as f:
        return json.load(f)


def summarise(j, cores):
    ranks = j["ranks"]
    cpu = [r["render_cpu_s"] for r in j["per_rank"]]
    overhead = sum(max(r["phases_cpu_s"][p] for r in j["per_rank"]) for p in OVERHEAD_PHASES)
    return {"render": max(cpu), "total": overhead + max(cpu), "overhead": overhead,
            "lb_estimated": j["load_balance_estimated_pct"], "lb_actual": j["load_balance_actual_pct"],
            "bytes_sent": sum(r["bytes_sent"] for r in j["per_rank"]),
            "replication": sum(r["triangles_received"] for r in j["per_rank"]) / max(1, j["triangles"])}


def plot(results, sizes, ranks, out_dir, cores):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    note = f"P ranks on {cores} cores: times are per-rank thread CPU (slowest rank), see docs/parallel.md"
    styles = {"horizontal": "-o", "recursive": "--s"}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, key, title in ((axes[0], "total", "total execution time"), (axes[1], "render", "rendering phase")):
        for scheme in ("horizontal", "recursive"):
            for size in sizes:
                s = [results[scheme][size][str(p)]["speedup_" + key] for p in ranks]
                ax.plot(ranks, s, styles[scheme], label=f"{scheme} {size}", markersize=4)
        ax.plot(ranks, ranks, ":", color="grey", label="ideal")
        ax.set_title(f"Fig. 3 (paper): speed-up, {title}")
        ax.set_xlabel("P (ranks)")
        ax.set_ylabel("speed-up")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Blunt Fin, 381,548 faces, mean of 3 views. " + note, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "figure3-speedup.png"), dpi=110)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, key, title in ((axes[0], "lb_estimated", "estimated (Eq. 1)"), (axes[1], "lb_actual", "actual")):
        for scheme in ("horizontal", "recursive"):
            for size in sizes:
                s = [results[scheme][size][str(p)][key] for p in ranks]
                ax.plot(ranks, s, styles[scheme], label=f"{scheme} {size}", markersize=4)
        ax.set_title(f"Fig. 4 (paper): load balance, {title} render times")
        ax.set_xlabel("P (ranks)")
        ax.set_ylabel("load balance (%)")
        ax.set_ylim(0, 102)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Blunt Fin, mean of 3 views. " + note, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "figure4-load-balance.png"), dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "tetscan"))
    ap.add_argument("--mesh", default=MESH)
    ap.add_argument("--sizes", default="256x256,512x512")
    ap.add_argument("--ranks", default=",".join(str(p) for p in range(1, 17)))
    ap.add_argument("--cores", type=int, default=os.cpu_count())
    ap.add_argument("--out-dir", default=os.path.join(ROOT, "docs", "parallel"))
    args = ap.parse_args()
    sizes = args.sizes.split(",")
    ranks = [int(p) for p in args.ranks.split(",")]
    os.makedirs(args.out_dir, exist_ok=True)
    raw = []
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for scheme in ("horizontal", "recursive"):
            results[scheme] = {}
            for size in sizes:
                results[scheme][size] = {}
                for p in ranks:
                    per_view = []
                    for view in VIEWS:
                        j = run(args.binary, args.mesh, p, scheme, size, view, tmp)
                        s = summarise(j, args.cores)
                        per_view.append(s)
                        raw.append({"scheme": scheme, "size": size, "ranks": p, "view": view, **s,
                                    "per_rank": [{k: r[k] for k in ("region", "estimated_work", "render_cpu_s",
                                                                    "render_s", "triangles_received", "bytes_sent")}
                                                 for r in j["per_rank"]]})
                    mean = {k: sum(v[k] for v in per_view) / len(per_view) for k in per_view[0]}
                    results[scheme][size][str(p)] = mean
                    print(f"{scheme} {size} P={p}: render {mean['render']:.3f} s, total {mean['total']:.3f} s, "
                          f"LB est {mean['lb_estimated']:.1f}% act {mean['lb_actual']:.1f}%", file=sys.stderr)
    # Speed-ups against one serial time per size: at P = 1 both schemes run the same serial renderer, so
    # the faster of their two measurements is the one less disturbed by other load on the machine.
    for size in sizes:
        base = {k: min(results[s][size][str(ranks[0])][k] for s in results) for k in ("render", "total")}
        for scheme in results:
            for p in ranks:
                m = results[scheme][size][str(p)]
                m["speedup_render"] = base["render"] / m["render"]
                m["speedup_total"] = base["total"] / m["total"]
    out = {"mesh": args.mesh, "views": VIEWS, "cores": args.cores, "ranks": ranks, "sizes": sizes,
           "method": "per-rank thread CPU time: slowest rank of the render phase, plus the slowest rank of each other phase",
           "results": results, "runs": raw}
    with open(os.path.join(args.out_dir, "bench-parallel.json"), "w") as f:
        json.dump(out, f, indent=1)
    plot(results, sizes, ranks, args.out_dir, args.cores)
    # A markdown table for docs/parallel.md.
    lines = ["| scheme | size | P | speed-up total | speed-up render | LB estimated % | LB actual % |",
             "|---|---|---|---|---|---|---|"]
    for scheme in results:
        for size in sizes:
            for p in ranks:
                m = results[scheme][size][str(p)]
                if p in (1, 2, 4, 8, 16):
                    lines.append(f"| {scheme} | {size} | {p} | {m['speedup_total']:.2f} | {m['speedup_render']:.2f} | "
                                 f"{m['lb_estimated']:.1f} | {m['lb_actual']:.1f} |")
    with open(os.path.join(args.out_dir, "bench-parallel-table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
