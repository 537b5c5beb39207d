"""The Play callbacks of notebooks 06, 07 and 08, off-screen: what each frame costs before it is drawn.

Run on demand (not a test)::

    .venv/bin/python benchmarks/bench_play_callbacks.py
    PYTHONPATH=/tmp/older-tree .venv/bin/python benchmarks/bench_play_callbacks.py --tree /tmp/older-tree

``--tree`` is a folder holding ``notebooks/`` (this checkout by default): 08's callback runs that tree's
own ``dual_quaternion_blend`` and ``dual_quaternion_skinning`` cells (the solution edition), as the
notebook does; with ``PYTHONPATH`` naming the same tree, its tpskin too. Each callback is called
``--calls`` times at times spread along its clip; the fastest and the median call are printed in ms.
Alternate trees run after run: these machines change speed from minute to minute.
"""

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

import tpskin

ROOT = Path(__file__).resolve().parents[1]


def notebook_functions(tree):
    """08's ``dual_quaternion_blend`` and ``dual_quaternion_skinning``, from the tree's notebook."""
    notebook = json.loads((Path(tree) / "notebooks" / "08-fixing-the-elbow.ipynb").read_text())
    names = {"np": np, "tpskin": tpskin}
    for cell in notebook["cells"]:
        source = "".join(cell["source"])
        if cell["cell_type"] == "code" and source.startswith(
            ("def dual_quaternion_blend", "def dual_quaternion_skinning")
        ):
            exec(
                source.split("\n\n\nfor ")[0], names
            )  # the definitions, not the figures after them
    return names["dual_quaternion_skinning"]


def callbacks(tree):
    """The three notebooks' Play callbacks, as they are written there, with their clip's length."""
    body = tpskin.assets.character()
    bend = body.clips["elbow_bend"]
    dense = tpskin.to_dense(body.weights, body.n_bones)
    vertices = body.mesh.vertices
    student_dqs = notebook_functions(tree)

    def waving(time=1.5):  # 06: two dense LBS (1/d and heat weights in the notebook)
        transforms = body.skinning_transforms(time, "wave")
        return {name: tpskin.linear_blend_skinning(vertices, dense, transforms) for name in "ab"}

    def bending_07(time=1.5):  # 07: sparse LBS
        transforms = body.skinning_transforms(time, bend)
        return {"body": tpskin.linear_blend_skinning(vertices, body.weights, transforms)}

    def bending_08(time=1.5):  # 08: sparse LBS and the student's DQS
        transforms = body.skinning_transforms(time, bend)
        return {
            "lbs": tpskin.linear_blend_skinning(vertices, body.weights, transforms),
            "dqs": student_dqs(vertices, dense, transforms),
        }

    return {
        "06 wave": (waving, body.clips["wave"].duration),
        "07 elbow bend": (bending_07, bend.duration),
        "08 elbow bend": (bending_08, bend.duration),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--tree", default=str(ROOT), help="folder holding notebooks/ (default: ours)"
    )
    parser.add_argument("--calls", type=int, default=40)
    args = parser.parse_args()
    print(f"tpskin from {Path(tpskin.__file__).parent}, notebooks from {args.tree}")
    for name, (callback, duration) in callbacks(args.tree).items():
        callback()  # the first call: caches, imports
        seconds = []
        for t in np.linspace(0.0, duration, args.calls):
            start = time.perf_counter()
            callback(float(t))
            seconds.append(time.perf_counter() - start)
        print(
            f"  {name:<14} fastest {1e3 * min(seconds):6.2f} ms, "
            f"median {1e3 * statistics.median(seconds):6.2f} ms"
        )


if __name__ == "__main__":
    main()
