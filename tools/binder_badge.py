"""Point README.md's Binder badge at this repository's GitHub home, read from the git remote.

    python tools/binder_badge.py             # print the badge line for the remote "origin"
    python tools/binder_badge.py --write     # and put it into README.md
    python tools/binder_badge.py --repo OWNER/NAME --write   # without a GitHub remote

Exits with 2, saying why, when the remote is not a GitHub repository (and no --repo is given): the owner is
never guessed.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
BADGE = re.compile(
    r"^\[!\[Binder\]\(https://mybinder\.org/badge_logo\.svg\)\]\(https://mybinder\.org/v2/gh/[^)]*\)$",
    re.M,
)
URLPATH = "urlpath=lab/tree/work/00-start-here.ipynb"


def github_repo(url: str) -> str | None:
    """``owner/name`` of a GitHub remote URL (https or ssh), else None.

    >>> github_repo("git@github.com:someone/tpskin.git"), github_repo("https://github.com/a-b/c.d/")
    ('someone/tpskin', 'a-b/c.d')
    >>> github_repo("https://gitlab.com/someone/tpskin") is None
    True
    """
    match = re.match(
        r"^(?:https?://|ssh://git@|git@)github\.com[:/]([\w.-]+)/([\w.-]+?)(?:\.git)?/?$",
        url.strip(),
    )
    return f"{match.group(1)}/{match.group(2)}" if match else None


def badge(repo: str) -> str:
    return f"[![Binder](https://mybinder.org/badge_logo.svg)](https://mybinder.org/v2/gh/{repo}/HEAD?{URLPATH})"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--repo", help="OWNER/NAME on GitHub (default: from `git remote get-url <remote>`)"
    )
    parser.add_argument("--remote", default="origin")
    parser.add_argument("--write", action="store_true", help="rewrite README.md's badge line")
    args = parser.parse_args(argv)
    repo = args.repo
    if repo is None:
        got = subprocess.run(
            ["git", "-C", str(README.parent), "remote", "get-url", args.remote],
            capture_output=True,
            text=True,
        )
        repo = github_repo(got.stdout) if got.returncode == 0 else None
        if repo is None:
            where = got.stdout.strip() or got.stderr.strip() or "no such remote"
            print(
                f"binder_badge: the remote {args.remote!r} is not a GitHub repository ({where}); "
                "add it (git remote add origin https://github.com/OWNER/NAME) or pass --repo OWNER/NAME",
                file=sys.stderr,
            )
            return 2
    elif not re.fullmatch(r"[\w.-]+/[\w.-]+", repo):
        print(f"binder_badge: --repo wants OWNER/NAME, not {repo!r}", file=sys.stderr)
        return 2
    line = badge(repo)
    print(line)
    if args.write:
        text = README.read_text()
        if not BADGE.search(text):
            print("binder_badge: README.md has no Binder badge line to replace", file=sys.stderr)
            return 2
        README.write_text(BADGE.sub(line, text, count=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
