"""The class summary: one self-contained HTML page an instructor reads after grading (``class.html``).

`write_class_summary` writes, from the grades, the gradebook rows and the similar pairs:

* the class at a glance: how many students, the median and the quartiles of the final percentage,
  and the distribution of the final percentages as a histogram (an inline SVG: the page needs no
  other file and no network);
* per exercise, in notebook order: its pass rate, the mean points, and the most frequent reasons
  and diagnoses (the check's ``↳`` line) among the students it failed for;
* the students to look at: tampering, late submissions, similar solutions — each similar pair with
  the two students' code of the exercises that match, side by side. A similar pair is a question
  for the instructor, never a penalty by itself;
* every student's final points, percentage and flags.

The page holds no time stamp and no random identifier: the same grades give the same file.
"""

from __future__ import annotations

import html
import io
import statistics
from collections import Counter
from pathlib import Path

__all__ = ["write_class_summary", "score_histogram_svg"]

_STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 2em auto; max-width: 72em; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: .5em 0; } td, th { padding: .25em .6em; text-align: left;
vertical-align: top; border-bottom: 1px solid #eee; } th { background: #f4f4f4; }
td:first-child { white-space: nowrap; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.bar { display: inline-block; height: .8em; background: #4c78a8; }
pre { background: #f7f7f7; padding: .5em; white-space: pre-wrap; font-size: 12px; margin: 0; }
.pair { display: grid; grid-template-columns: 1fr 1fr; gap: 1em; } .flag { color: #a33; }
"""


def score_histogram_svg(percents, *, bins: int = 10) -> str:
    """An SVG histogram of final percentages (0 to 100, ``bins`` bars), as text to inline in HTML.

    >>> svg = score_histogram_svg([10, 55, 60, 100])
    >>> svg.startswith("<svg") and svg.count("<rect") == 10
    True
    """
    counts = [0] * bins
    for p in percents:
        counts[min(bins - 1, max(0, int(p // (100 / bins))))] += 1
    width, height, pad = 480, 200, 30
    bar = (width - 2 * pad) / bins
    top = max(counts) or 1
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height + 2 * pad}" '
        f'role="img" aria-label="distribution of the final percentages">'
    ]
    for i, n in enumerate(counts):
        h = height * n / top
        x, y = pad + i * bar, pad + height - h
        parts.append(
            f'<rect x="{x:.1f}" y="{y:.1f}" width="{bar - 2:.1f}" height="{h:.1f}" fill="#4c78a8">'
            f"<title>{i * 100 // bins}–{(i + 1) * 100 // bins} %: {n}</title></rect>"
        )
        if n:
            parts.append(
                f'<text x="{x + bar / 2 - 1:.1f}" y="{y - 4:.1f}" font-size="11" text-anchor="middle">{n}</text>'
            )
    for i in range(0, bins + 1, max(1, bins // 5)):
        x = pad + i * bar
        parts.append(
            f'<text x="{x:.1f}" y="{pad + height + 16}" font-size="11" text-anchor="middle">{i * 100 // bins} %</text>'
        )
    parts.append(
        f'<line x1="{pad}" y1="{pad + height}" x2="{width - pad}" y2="{pad + height}" stroke="#555"/>'
    )
    parts.append("</svg>")
    return "".join(parts)


def _e(text) -> str:
    return html.escape(str(text))


def _num(x: float) -> str:
    return f"{x:.2f}".rstrip("0").rstrip(".")


def _exercise_rows(grades, rows):
    """Per (notebook, exercise): [passed, total, reasons Counter, diagnoses Counter, mean points]."""
    stats = {}
    for grade in grades:
        for check in grade.checks:
            s = stats.setdefault((grade.notebook, check.exercise), [0, 0, Counter(), Counter()])
            s[1] += 1
            if check.passed:
                s[0] += 1
                continue
            if check.reason:
                s[2][check.reason] += 1
            diagnosis = getattr(check, "diagnosis", "")
            if diagnosis:
                s[3][diagnosis] += 1
    means = {}
    for key in stats:
        earned = [r.by_exercise[key] for r in rows if key in r.by_exercise]
        means[key] = statistics.fmean(earned) if earned else 0.0
    return stats, means


def _most(counter, k=3):
    return "<br>".join(f"{_e(text)} <b>×{n}</b>" for text, n in counter.most_common(k)) or "—"


def write_class_summary(path, *, title, grades, rows, pairs=(), solutions=None) -> Path:
    """Write ``class.html``: the class's results on one self-contained page (see the module).

    Parameters
    ----------
    path : str or Path
        Where to write.
    title : str
        The assignment's name.
    grades : iterable of NotebookGrade
        The grades the rows were made from (each check's ``reason`` and ``diagnosis``).
    rows : list of tpskin.grading.gradebook.GradebookRow
    pairs : iterable of tpskin.grading.similarity.SimilarPair
    solutions : mapping, optional
        ``{student: {exercise: source}}``: the code shown beside each similar pair.

    Returns
    -------
    Path
    """
    grades = list(grades)
    finals = [r.final_percent for r in rows]
    out = io.StringIO()
    w = out.write
    w(
        f'<!doctype html>\n<html lang="en"><head><meta charset="utf-8"><title>{_e(title)}: class summary</title>'
    )
    w(f"<style>{_STYLE}</style></head><body>\n<h1>{_e(title)}: class summary</h1>\n")
    if rows:
        q = statistics.quantiles(finals, n=4) if len(finals) > 1 else [finals[0]] * 3
        w(
            f"<p>{len(rows)} students. Final percentage: median {_num(statistics.median(finals))} %, "
            f"quartiles {_num(q[0])} % and {_num(q[2])} %.</p>\n"
        )
    else:
        w("<p>No student was graded.</p>\n")
    w("<p>Final percentages (after the late policy): students per tenth.</p>\n")
    w(score_histogram_svg(finals))
    _write_exercises(w, grades, rows)
    _write_flagged(w, rows, list(pairs), solutions or {})
    w(
        "<h2>Students</h2>\n<table><tr><th>student</th><th>points</th><th>final</th><th>%</th><th>flags</th></tr>\n"
    )
    for r in rows:
        w(
            f"<tr><td>{_e(r.student)}</td><td class=num>{_num(r.points)}/{_num(r.max_points)}</td>"
            f"<td class=num>{_num(r.final)}</td><td class=num>{_num(r.final_percent)}</td>"
            f"<td class=flag>{_e('; '.join(r.flags))}</td></tr>\n"
        )
    w("</table>\n</body></html>\n")
    path = Path(path)
    path.write_text(out.getvalue(), encoding="utf-8")
    return path


def _write_exercises(w, grades, rows):
    stats, means = _exercise_rows(grades, rows)
    w("<h2>Exercises</h2>\n<table><tr><th>notebook</th><th>exercise</th><th>pass rate</th>")
    w("<th>mean points</th><th>most frequent reasons</th><th>most frequent diagnoses</th></tr>\n")
    for (notebook, exercise), (passed, total, reasons, diagnoses) in stats.items():
        share = passed / total if total else 0.0
        w(
            f"<tr><td>{_e(notebook)}</td><td>{_e(exercise)}</td><td class=num>{passed}/{total} "
            f'<span class=bar style="width:{share * 4:.2f}em"></span></td>'
            f"<td class=num>{_num(means[notebook, exercise])}</td><td>{_most(reasons)}</td>"
            f"<td>{_most(diagnoses)}</td></tr>\n"
        )
    w("</table>\n")


def _write_flagged(w, rows, pairs, solutions):
    w("<h2>To look at</h2>\n")
    flagged = [r for r in rows if any(not f.startswith("similar") for f in r.flags)]
    if flagged:
        w("<ul>\n")
        for r in flagged:
            w(
                f"<li>{_e(r.student)}: {_e('; '.join(f for f in r.flags if not f.startswith('similar')))}</li>\n"
            )
        w("</ul>\n")
    if not pairs:
        w("<p>No similar solutions.</p>\n")
        return
    w(
        "<p>Similar solutions (names, comments and layout set aside; the code every student was given "
        "and what many wrote alike do not count). A question to ask, not a verdict.</p>\n"
    )
    for p in pairs:
        w(
            f"<details><summary><b>{_e(p.first)}</b> and <b>{_e(p.second)}</b>: {_num(100 * p.score)} % "
            f"of the smaller solution's fingerprints shared ({p.shared}); matching: "
            f"{_e(', '.join(p.exercises) or '—')}</summary>\n"
        )
        for exercise in p.exercises:
            a = solutions.get(p.first, {}).get(exercise, "")
            b = solutions.get(p.second, {}).get(exercise, "")
            w(f"<p>{_e(exercise)}</p><div class=pair><pre>{_e(a)}</pre><pre>{_e(b)}</pre></div>\n")
        w("</details>\n")
