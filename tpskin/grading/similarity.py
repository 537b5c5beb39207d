"""Similar solutions across a class: token fingerprints in the spirit of MOSS's winnowing.

Two students whose solution cells are the same once comments, whitespace, strings and the names they
chose are set aside are listed as a pair, with the exercises where their code matches. A pair is a
question for the instructor, never a penalty by itself: short exercises have few ways to be written,
and students may work together where the course allows it.

How a solution becomes fingerprints (Schleimer, Wilkerson and Aiken, *Winnowing: local algorithms for
document fingerprinting*, SIGMOD 2003, the method behind MOSS):

1. `normalised_tokens`: a lexer splits the code; comments and whitespace go, every string
   becomes ``S``, every name a student chose becomes ``V`` (keywords, builtins and attribute names
   such as ``np.cross``'s ``cross`` stay: they carry the algorithm, not the student's naming);
2. every run of `K` consecutive tokens is hashed (a stable hash: the same class gives the same pairs
   in any process, in any shard);
3. `winnow`: in every window of `WINDOW` consecutive hashes the smallest is kept. Any shared run of at
   least ``K + WINDOW - 1`` tokens is then guaranteed to give a shared fingerprint.

What everyone has is no evidence: fingerprints of the code the student edition hands out (the stubs,
the hints) and fingerprints shared by many students (`similar_pairs`' ``common``) are set aside before
pairs are scored. A pair's score is the share of the smaller solution's fingerprints that the other
also has.
"""

from __future__ import annotations

import builtins
import functools
import keyword
import math
import re
import zlib
from collections import defaultdict
from collections.abc import Mapping
from dataclasses import dataclass

from ..cells import solution_cells as _solution_cells

__all__ = [
    "K",
    "WINDOW",
    "normalised_tokens",
    "winnow",
    "fingerprints",
    "SimilarPair",
    "similar_pairs",
    "solution_cells",
]

K = 6  # tokens per hashed run
WINDOW = 4  # hashes per winnowing window: a shared run of K + WINDOW - 1 = 9 tokens is always seen

_KEPT_NAMES = frozenset(keyword.kwlist) | frozenset(dir(builtins))
# One pass of a lexer: the first alternative that matches wins, so a "#" inside a string is no comment
_LEXER = re.compile(
    r"""(?P<comment>\#[^\n]*)"""
    r"""|(?P<string>[rRbBuUfF]{0,2}(?:'\'\'[\s\S]*?\'\'\'|\"\"\"[\s\S]*?\"\"\"|'(?:[^'\\\n]|\\.)*'"""
    r"""|"(?:[^"\\\n]|\\.)*"))"""
    r"""|(?P<name>[^\W\d]\w*)"""
    r"""|(?P<number>\d[\w.]*|\.\d[\w.]*)"""
    r"""|(?P<op>\*\*=?|//=?|->|[-+*/%@&|^<>=!:]=|<<=?|>>=?|\S)"""
)


def normalised_tokens(source: str) -> list[str]:
    """The tokens of Python ``source`` with what a copier changes at no cost set aside.

    Comments and all whitespace (blank lines, spacing, indentation) are dropped, strings become
    ``"S"``, the names a student chose become ``"V"``; keywords, builtins, numbers, operators and
    attribute names (after a ``.``) are kept. A lexer, not Python's parser: unfinished code (a cell
    left half written) still gives its tokens.

    >>> normalised_tokens("def area(a, b):  # mine\\n    return abs(np.cross(a, b)) / 2\\n")
    ... # doctest: +NORMALIZE_WHITESPACE
    ['def', 'V', '(', 'V', ',', 'V', ')', ':', 'return', 'abs', '(', 'V', '.', 'cross', '(', 'V',
     ',', 'V', ')', ')', '/', '2']
    >>> normalised_tokens("s = '# no comment'  # a comment")
    ['V', '=', 'S']
    """
    out = []
    previous = None
    for match in _LEXER.finditer(source):
        kind, text = match.lastgroup, match.group()
        if kind == "comment":
            continue
        if kind == "string":
            text = "S"
        elif kind == "name" and text not in _KEPT_NAMES and previous != ".":
            text = "V"
        out.append(text)
        previous = text
    return out


_CODES = {}  # token -> a stable integer (Python's str hash changes from process to process)


def _code(token):
    code = _CODES.get(token)
    if code is None:
        code = _CODES[token] = zlib.crc32(token.encode())
    return code


def winnow(hashes, window: int = WINDOW) -> set[int]:
    """The fingerprints MOSS keeps of a sequence of hashes: the smallest of each window.

    A sequence shorter than the window keeps its smallest hash. The example is the paper's (its
    figure 2: windows of 4 over 17 hashes keep 17, 8 and 39).

    >>> sorted(winnow([77, 74, 42, 17, 98, 50, 17, 98, 8, 88, 67, 39, 77, 74, 42, 17, 98], 4))
    [8, 17, 39]
    """
    hashes = list(hashes)
    if window < 1:
        raise ValueError(f"window must be at least 1, got {window}")
    if len(hashes) <= window:
        return {min(hashes)} if hashes else set()
    return {min(hashes[start : start + window]) for start in range(len(hashes) - window + 1)}


def fingerprints(source: str, *, k: int = K, window: int = WINDOW) -> set[int]:
    """The winnowed fingerprints of a solution's `normalised_tokens` (empty for fewer than ``k``).

    >>> a = "def f(u, v):\\n    w = u + v  # sum\\n    return w * w\\n"
    >>> b = "def g(x, y):\\n    s = x + y\\n\\n    return s * s\\n"
    >>> fingerprints(a) == fingerprints(b) != set()
    True
    """
    return set(_fingerprints(source, k, window))


@functools.lru_cache(maxsize=4096)  # a class hands in the same untouched cells many times
def _fingerprints(source, k, window):
    if k < 1:
        raise ValueError(f"k must be at least 1, got {k}")
    codes = [_code(t) for t in normalised_tokens(source)]
    runs = [hash(tuple(codes[i : i + k])) for i in range(len(codes) - k + 1)]  # ints: stable
    return frozenset(winnow(runs, window))


@dataclass(frozen=True)
class SimilarPair:
    """Two students whose solutions share most of their fingerprints.

    Attributes
    ----------
    first, second : str
        The students, in sorted order.
    score : float
        The share of the smaller solution's fingerprints (those that count: see `similar_pairs`) that
        the other solution also has, in ``[0, 1]``.
    shared : int
        How many fingerprints they share.
    exercises : tuple of str
        The exercises whose solutions match on their own (score at or above the threshold), sorted.
    """

    first: str
    second: str
    score: float
    shared: int
    exercises: tuple[str, ...]


def similar_pairs(
    solutions: Mapping[str, Mapping[str, str]],
    *,
    starter: Mapping[str, str] | None = None,
    threshold: float = 0.8,
    min_shared: int = 12,
    common: float = 0.1,
) -> list[SimilarPair]:
    """The pairs of students whose solution cells are alike once names and comments are set aside.

    Parameters
    ----------
    solutions : mapping of str to mapping of str to str
        ``{student: {exercise: source}}``: each student's solution cells, by exercise.
    starter : mapping of str to str, optional
        ``{exercise: source}`` of the code every student was given (the student edition's cells):
        its fingerprints are no evidence and are set aside.
    threshold : float
        A pair is listed when its score is at least this.
    min_shared : int
        ... and when it shares at least this many fingerprints (a few one-line answers written alike
        by chance are not a pair).
    common : float
        A fingerprint held by more than ``max(3, common * n_students)`` students is set aside: what
        many write alike is the exercise's natural answer, not a copy.

    Returns
    -------
    list of SimilarPair
        Sorted by decreasing score, then by names.

    Raises
    ------
    ValueError
        If ``threshold`` or ``common`` is outside ``[0, 1]`` or ``min_shared`` is below 1.

    Examples
    --------
    >>> mine = "def area(a, b):\\n    n = np.cross(a, b)\\n    return np.linalg.norm(n) / 2\\n"
    >>> copy = "def area(p, q):  # my own\\n    c = np.cross(p, q)\\n    return np.linalg.norm(c) / 2\\n"
    >>> other = "def area(a, b):\\n    return 0.5 * math.sqrt(sum(x * x for x in np.cross(a, b)))\\n"
    >>> pairs = similar_pairs({"ann": {"area": mine}, "bob": {"area": copy}, "cy": {"area": other}},
    ...                       min_shared=3)
    >>> [(p.first, p.second, p.score, p.exercises) for p in pairs]
    [('ann', 'bob', 1.0, ('area',))]
    """
    if not 0 <= threshold <= 1 or not 0 <= common <= 1:
        raise ValueError(f"threshold and common must be in [0, 1], got {threshold} and {common}")
    if min_shared < 1:
        raise ValueError(f"min_shared must be at least 1, got {min_shared}")
    given = {name: _given(code) for name, code in (starter or {}).items()}
    prints = {
        student: {
            exercise: fingerprints(code) - given.get(exercise, set())
            for exercise, code in cells.items()
        }
        for student, cells in solutions.items()
    }
    holders = defaultdict(set)  # (exercise, fingerprint) -> students
    for student, cells in prints.items():
        for exercise, kept in cells.items():
            for f in kept:
                holders[exercise, f].add(student)
    too_common = max(3, math.floor(common * len(prints)))
    counted = defaultdict(dict)  # student -> {exercise: fingerprints that count}
    together = defaultdict(lambda: defaultdict(int))  # (a, b) -> {exercise: shared}
    for (exercise, f), who in holders.items():
        if len(who) > too_common:
            continue
        for student in who:
            counted[student].setdefault(exercise, set()).add(f)
        ordered = sorted(who)
        for i, a in enumerate(ordered):
            for b in ordered[i + 1 :]:
                together[a, b][exercise] += 1
    pairs = []
    for (a, b), by_exercise in together.items():
        shared = sum(by_exercise.values())
        size = min(_size(counted[a]), _size(counted[b]))
        score = shared / size
        if shared < min_shared or score < threshold:
            continue
        matching = tuple(
            sorted(
                exercise
                for exercise, n in by_exercise.items()
                if n / min(len(counted[a][exercise]), len(counted[b][exercise])) >= threshold
            )
        )
        pairs.append(SimilarPair(a, b, round(score, 3), shared, matching))
    return sorted(pairs, key=lambda p: (-p.score, p.first, p.second))


def _given(code):
    """The starter's fingerprints, its comments read as code too (a hint's code is given)."""
    uncommented = re.sub(r"(?m)^(\s*)#\s?(?:[A-Za-z ]+:)?\s*", r"\1", code)
    return fingerprints(code) | fingerprints(uncommented)


def solution_cells(nb) -> dict[str, str]:
    """``{exercise: source}`` of a notebook's solution cells.

    Those `tpskin.cells.solution_cells` finds, cells that lost nbgrader's metadata included (by the
    checked function they define); a second cell for one function is joined to the first.
    """
    found = {}
    for name, source in _solution_cells(nb, by_definition=True):
        found[name] = (found.get(name, "") + "\n" + source).lstrip("\n")
    return found


def _size(by_exercise):
    return sum(len(kept) for kept in by_exercise.values())
