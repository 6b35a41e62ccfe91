#!/usr/bin/python3
"""Fit the work model of the paper (Eq. 1, WL = a NT + b NS + c NP) to measured render times.

Runs `mpirun -np P tetscan render --stats` over several datasets, views, rank counts and both schemes;
each rank of each run is one sample: its bounding-box estimate (NT, NS, NP: `estimated_counts`, the
numbers the partitioner has) against its measured thread CPU render time (`render_cpu_s`). a, b, c are
the non-negative least-squares fit (seconds per triangle, span, pixel), written with the fit's error to
data/work-model.json, which `tetscan render` reads.

  tools/calibrate_work_model.py --binary build/src/cli/tetscan --out data/work-model.json
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "data")
DATASETS = {
    "bluntfin": os.path.join(SHARED, "bluntfin", "bluntfin_tets.vtk"),
    "comb": os.path.join(SHARED, "comb", "comb_tets.vtk"),
    "spx": os.path.join(SHARED, "spx", "SPX.OFF"),
    "default-scene": os.path.join(ROOT, "data", "default-scene.vtk"),
}
VIEWS = [(0, 0, 1.0), (40, 25, 1.3), (100, -15, 1.0)]  # azimuth, elevation, zoom


def mpi_env():
    env = dict(os.environ)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def render(binary, mesh, ranks, scheme, size, view, stats, work_model=None):
    az, el, zoom = view
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), binary, "render", mesh, "-o",
           os.path.join(os.path.dirname(stats), "frame.exr"), "--size", size, "--azimuth", str(az),
           "--elevation", str(el), "--zoom", str(zoom), "--scheme", scheme, "--stats", stats, "--quiet"]
    if work_model:
        cmd += ["--work-model", work_model]
    subprocess.run(cmd, check=True, env=mpi_env(), timeout=900)
    with open(stats) as f:
        return json.load(f)


def nnls(x, t):
    """Least squares with non-negative coefficients (active set: drop a negative one and refit)."""
    active = list(range(x.shape[1]))
    while True:
        k, *_ = np.linalg.lstsq(x[:, active], t, rcond=None)
        if (k >= 0).all() or len(active) == 1:
            full = np.zeros(x.shape[1])
            full[active] = np.maximum(k, 0)
            return full
        active.pop(int(np.argmin(k)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "tetscan"))
    ap.add_argument("--datasets", default="bluntfin,comb,spx,default-scene")
    ap.add_argument("--ranks", default="2,4,8")
    ap.add_argument("--sizes", default="256x256,512x512")
    ap.add_argument("--views", type=int, default=len(VIEWS), help="how many of the built-in views")
    ap.add_argument("--out", default=os.path.join(ROOT, "data", "work-model.json"))
    args = ap.parse_args()

    rows, times, labels = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        stats = os.path.join(tmp, "stats.json")
        for name in args.datasets.split(","):
            mesh = DATASETS[name]
            if not os.path.exists(mesh):
                print(f"skipping {name}: {mesh} is absent", file=sys.stderr)
                continue
            for size in args.sizes.split(","):
                for view in VIEWS[:args.views]:
                    for ranks in [int(p) for p in args.ranks.split(",")]:
                        for scheme in ("horizontal", "recursive"):
                            j = render(args.binary, mesh, ranks, scheme, size, view, stats)
                            for r in j["per_rank"]:
                                c = r["estimated_counts"]
                                if c["triangles"] == 0:
                                    continue
                                rows.append([c["triangles"], c["spans"], c["pixels"]])
                                times.append(r["render_cpu_s"])
                                labels.append(f"{name} {size} {view} P={ranks} {scheme} rank {r['rank']}")
                            print(f"{name} {size} view {view} P={ranks} {scheme}: {len(rows)} samples",
                                  file=sys.stderr)
    x, t = np.array(rows, dtype=float), np.array(times, dtype=float)
    k = nnls(x, t)
    pred = x @ k
    rel = (pred - t) / np.maximum(t, 1e-12)
    rms_rel = float(np.sqrt(np.mean(rel ** 2)))
    r2 = float(1 - np.sum((pred - t) ** 2) / np.sum((t - t.mean()) ** 2))
    worst = int(np.argmax(np.abs(rel)))
    model = {
        "a": float(k[0]), "b": float(k[1]), "c": float(k[2]),
        "units": "seconds of thread CPU time per triangle (a), span (b) and pixel (c) of the bounding-box estimate",
        "fit": {"samples": int(len(t)), "rms_relative_error": rms_rel, "r2": r2,
                "max_relative_error": float(rel[worst]), "max_error_sample": labels[worst],
                "rms_error_s": float(np.sqrt(np.mean((pred - t) ** 2)))},
        "measured_on": {"machine": platform.node(), "cpu_count": os.cpu_count(), "datasets": args.datasets,
                        "ranks": args.ranks, "sizes": args.sizes},
    }
    with open(args.out, "w") as f:
        json.dump(model, f, indent=2)
        f.write("\n")
    print(json.dumps(model, indent=2))


if __name__ == "__main__":
    main()
