"""What every benchmark under tools/ does with its result: print the JSON, write it to --json, and give the
plotting code a headless pyplot (imported only when a plot is asked for: matplotlib is slow to load)."""
import json
import os


def emit_json(result, path=None):
    """Prints `result` as indented JSON on stdout and, with a path, writes it there too (folders created)."""
    text = json.dumps(result, indent=2)
    print(text)
    if path:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "w") as f:
            f.write(text + "\n")


def pyplot():
    """matplotlib.pyplot on the Agg back end (no display needed)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt

