"""``python -m engine lessons``: the teaching scenarios (:mod:`engine.lessons`) as JSON.

``lessons --json`` lists every lesson: its question, the settings it loads (model, parameters,
method, view, selected mode), the values it reproduces (published value or model reference,
unit, source, tolerance) and what to notice. ``--lesson ID`` (repeatable) selects lessons;
``--check`` also computes each compared value through the engine and reports the reference,
the computed value, the difference and whether it lies within the lesson's tolerance.
"""
from __future__ import annotations

from engine.cli import options
from engine.lessons import LESSONS, check_lesson, lesson

__all__ = ["run"]


def run(argv) -> dict:
    p = options.CliParser(prog="python -m engine lessons",
                          description="teaching scenarios: settings, published values, what to notice")
    p.add_argument("--lesson", action="append", metavar="ID", help="only this lesson (repeatable)")
    p.add_argument("--check", action="store_true",
                   help="compute each compared value and report its difference and pass/fail")
    p.add_argument("--json", action="store_true", help="print JSON (the only output format)")
    args = p.parse_args(argv)
    chosen = [lesson(i) for i in args.lesson] if args.lesson else list(LESSONS)
    docs = []
    for x in chosen:
        doc = x.to_dict()
        if args.check:
            checked = check_lesson(x)
            doc["check"] = checked.to_dict()
        docs.append(doc)
    out = {"lessons": docs}
    if args.check:
        out["passed"] = all(d["check"]["passed"] for d in docs)
    return out
