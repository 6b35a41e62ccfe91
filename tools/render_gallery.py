#!/usr/bin/python3
"""Render every dataset of ../shared/data (and the bundled default scene) from several views into
docs/images/, for the documentation: outside perspective, orthographic along an axis, and a view from inside
the mesh. Prints the commands it runs.

  tools/render_gallery.py [--size 256x256] [--out docs/images]
"""
import argparse
import json
import os
import re
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(os.path.dirname(ROOT), "shared", "data")
MESHES = {
    "default-scene": os.path.join(ROOT, "data", "default-scene.vtk"),
    "spx": os.path.join(DATA, "spx", "SPX.OFF"),
    "post": os.path.join(DATA, "vtkdata_post_small", "post.vtk"),
    "bluntfin": os.path.join(DATA, "bluntfin", "bluntfin_tets.vtk"),
    "comb": os.path.join(DATA, "comb", "comb_tets.vtk"),
}


def bounds(binary, mesh):
    out = subprocess.run([binary, "info", mesh], capture_output=True, text=True, check=True).stdout
    m = re.search(r"bounds: x \[(\S+), (\S+)\], y \[(\S+), (\S+)\], z \[(\S+), (\S+)\]", out)
    v = [float(x.replace(",", "")) for x in m.groups()]
    return (v[0], v[2], v[4]), (v[1], v[3], v[5])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="256x256")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "images"))
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "tetscan"))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name, mesh in MESHES.items():
        if not os.path.exists(mesh):
            print(f"skipping {name}: {mesh} is absent")
            continue
        lo, hi = bounds(args.binary, mesh)
        c = [(a + b) / 2 for a, b in zip(lo, hi)]
        e = [b - a for a, b in zip(lo, hi)]
        r = 0.5 * sum(x * x for x in e) ** 0.5
        views = {
            "ortho-z": {"eye": [c[0], c[1], c[2] + 3 * r], "target": c, "up": [0, 1, 0],
                        "projection": "orthographic", "height": 1.1 * max(e[0], e[1])},
            # From inside: near the centre, looking along +x with a wide field of view.
            "inside": {"eye": [c[0] - 0.15 * e[0], c[1] + 0.05 * e[1], c[2] + 0.05 * e[2]],
                       "target": [c[0] + e[0], c[1], c[2]], "up": [0, 0, 1], "projection": "perspective",
                       "fov_y_deg": 80},
        }
        jobs = [("perspective", ["--azimuth", "35", "--elevation", "25"])]
        for vname, v in views.items():
            path = os.path.join(args.out, f"{name}-{vname}.json")
            json.dump(v, open(path, "w"))
            jobs.append((vname, ["--view", path]))
        for vname, opts in jobs:
            out = os.path.join(args.out, f"{name}-{vname}.png")
            cmd = [args.binary, "render", mesh, "--size", args.size, "--quiet", "-o", out, *opts]
            print(" ".join(os.path.relpath(x, ROOT) if os.path.isabs(x) else x for x in cmd))
            subprocess.run(cmd, check=True)


if __name__ == "__main__":
    main()
