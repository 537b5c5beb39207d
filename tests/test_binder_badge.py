"""tools/binder_badge.py: the Binder badge's owner comes from the git remote, never guessed."""

import importlib.util
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parents[1] / "tools" / "binder_badge.py"
spec = importlib.util.spec_from_file_location("binder_badge", TOOL)
binder_badge = importlib.util.module_from_spec(spec)
spec.loader.exec_module(binder_badge)


@pytest.mark.parametrize(
    ("url", "repo"),
    [
        ("https://github.com/someone/tpskin.git\n", "someone/tpskin"),
        ("git@github.com:some-one/tp.skin.git", "some-one/tp.skin"),
        ("ssh://git@github.com/a/b", "a/b"),
        ("https://gitlab.com/someone/tpskin.git", None),
        ("/srv/git/tpskin", None),
    ],
)
def test_the_repository_is_read_from_a_github_remote_only(url, repo):
    assert binder_badge.github_repo(url) == repo


def test_the_readme_has_the_badge_line_the_tool_rewrites(capsys):
    text = binder_badge.README.read_text()
    assert binder_badge.BADGE.search(text), (
        "README.md's Binder badge line changed: tools/binder_badge.py no longer finds it"
    )
    assert binder_badge.main(["--repo", "someone/tpskin"]) == 0
    line = capsys.readouterr().out.strip()
    assert line == binder_badge.badge("someone/tpskin") and binder_badge.BADGE.fullmatch(line)
    assert binder_badge.main(["--repo", "not a repo"]) == 2
