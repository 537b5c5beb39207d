"""Regenerate the small OFF files shipped in ``assets/`` from the generators in `tpskin.assets`.

Usage::

    python assets/make_assets.py             # rewrite assets/*.off
    python assets/make_assets.py --check     # exit 1 if a shipped file is not what would be written
    python assets/make_assets.py --output DIR

Each file ``<name>.off`` is ``tpskin.write_off(path, tpskin.assets.SHIPPED[name]())``: the cube
keeps the lecture's six quads, every float is written so that it reads back bit for bit.
``tests/test_assets.py`` runs this script into a temporary folder and checks the shipped files are
byte-identical, so they stay reproducible: after changing a generator, run this script and commit
the files it writes.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import tpskin
from tpskin import assets

HERE = Path(__file__).resolve().parent


def write_all(folder):
    """Write every shipped mesh into ``folder``; return the paths written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, make in assets.SHIPPED.items():
        path = folder / f"{name}.off"
        tpskin.write_off(path, make())
        written.append(path)
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--output", type=Path, default=HERE, help="folder to write into (default: assets/)"
    )
    parser.add_argument(
        "--check", action="store_true", help="only compare with the files in --output"
    )
    args = parser.parse_args(argv)
    if not args.check:
        for path in write_all(args.output):
            print(f"wrote {path} ({path.stat().st_size} bytes)")
        return 0
    with tempfile.TemporaryDirectory() as scratch:
        stale = [
            path.name
            for path in write_all(scratch)
            if not (args.output / path.name).is_file()
            or (args.output / path.name).read_bytes() != path.read_bytes()
        ]
    if stale:
        print(
            f"out of date in {args.output}: {', '.join(stale)} (run python assets/make_assets.py)"
        )
        return 1
    print(f"{len(assets.SHIPPED)} shipped assets up to date in {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
