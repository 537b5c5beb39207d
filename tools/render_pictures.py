"""Run a notebook headless and write every picture it displays to PNG files, to look at them.

    python tools/render_pictures.py notebooks/02-normals.ipynb /tmp/pictures

Files are named <notebook>-cell<index>-<k>.png, in cell order.
"""

import base64
import os
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient


def main(notebook, outdir):
    os.environ["TPSKIN_VIEWER"] = "static"
    path = Path(notebook)
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    nb = nbformat.read(path, as_version=4)
    NotebookClient(
        nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    ).execute()
    written = []
    for index, cell in enumerate(nb.cells):
        for k, output in enumerate(
            o for o in cell.get("outputs", []) if "image/png" in o.get("data", {})
        ):
            target = out / f"{path.stem}-cell{index:02d}-{k}.png"
            target.write_bytes(base64.b64decode(output["data"]["image/png"]))
            written.append(target)
    for target in written:
        print(target)
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
