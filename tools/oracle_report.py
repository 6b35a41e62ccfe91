#!/usr/bin/python3
"""Report for one scene when a production-vs-oracle comparison fails: renders the scene with the production
renderer (accurate and midpoint) and the oracle, diffs them with `tetscan diff`, and writes a side-by-side
PNG (production, oracle, heat map) with the figures, plus the JSON figures.

  tools/oracle_report.py MESH [scene options passed to tetscan, e.g. --size 128x128 --azimuth 30] --out DIR

Files in DIR: production.exr, midpoint.exr, oracle.exr, heatmap.png, report.png, report.json.
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def tetscan(binary, *args, check=True):
    r = subprocess.run([binary, *args], capture_output=True, text=True)
    if check and r.returncode not in (0, 1):
        sys.exit(f"tetscan {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("--out", required=True)
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "tetscan"))
    ap.add_argument("--fail", default="1e-4", help="per-channel threshold of the verdict (default: 1e-4, SPEC section 4)")
    args, scene = ap.parse_known_args()
    os.makedirs(args.out, exist_ok=True)
    paths = {k: os.path.join(args.out, f"{k}.exr") for k in ("production", "midpoint", "oracle")}
    tetscan(args.binary, "render", args.mesh, *scene, "--quiet", "-o", paths["production"])
    tetscan(args.binary, "render", args.mesh, *scene, "--quiet", "--integrator", "midpoint", "-o", paths["midpoint"])
    tetscan(args.binary, "oracle", args.mesh, *scene, "--quiet", "-o", paths["oracle"])
    heat = os.path.join(args.out, "heatmap.png")
    figures = {}
    for name in ("production", "midpoint"):
        r = tetscan(args.binary, "diff", paths[name], paths["oracle"], "--fail", args.fail, "--json",
                    *(["--heatmap", heat] if name == "production" else []))
        figures[name] = json.loads(r.stdout)
        figures[name]["verdict_exit_code"] = r.returncode
    json.dump(figures, open(os.path.join(args.out, "report.json"), "w"), indent=2)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import OpenImageIO as oiio  # python3-openimageio, installed by tools/setup

    def load(path):
        buf = oiio.ImageBuf(path)
        return np.clip(buf.get_pixels(oiio.FLOAT)[:, :, :3], 0, 1)

    fig, axes = plt.subplots(1, 3, figsize=(12, 4.4))
    for ax, (title, img) in zip(axes, [("production (accurate)", load(paths["production"])),
                                       ("oracle", load(paths["oracle"])),
                                       ("|production - oracle|", plt.imread(heat))]):
        ax.imshow(img)
        ax.set_title(title)
        ax.axis("off")
    p, m = figures["production"], figures["midpoint"]
    fig.suptitle(f"{os.path.basename(args.mesh)} {' '.join(scene)}\n"
                 f"accurate: max {p['max_error']:.3g} rms {p['rms_error']:.3g}  |  "
                 f"midpoint: max {m['max_error']:.3g} rms {m['rms_error']:.3g}")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "report.png"), dpi=100)
    print(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main()
