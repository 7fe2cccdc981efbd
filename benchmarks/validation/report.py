"""What a case returns (its checks, comparisons, words and figures) and the report written
from them: markdown for docs/validation.md, validation.json, the figures beside the docs."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path


@dataclass
class Check:
    quantity: str
    reference: float
    computed: float
    tolerance: float  # on `error`
    relative: bool = True
    note: str = ""

    @property
    def error(self) -> float:
        diff = abs(self.computed - self.reference)
        return diff / abs(self.reference) if self.relative else diff

    @property
    def passed(self) -> bool:
        return bool(math.isfinite(self.computed) and self.error <= self.tolerance)

    def row(self) -> dict:
        return {**asdict(self), "computed": float(self.computed),
                "reference": float(self.reference), "error": float(self.error),
                "passed": self.passed}


@dataclass
class Comparison:
    """A published value beside the computed one for each setting the source might have used
    but does not state. Not a check: which row applies is not known, so none passes or fails."""
    quantity: str
    reference: float
    setting: str  # heading of the settings' column
    rows: list[tuple[float, float]]  # (setting, computed)
    text: str = ""  # what is compared and what the rows show, above the table

    def table(self) -> str:
        return (f"| {self.setting} | {self.quantity} | published | difference |\n"
                "|---|---|---|---|\n" + "\n".join(
                    f"| {s:g} | {v:.4g} | {self.reference:g} | {v / self.reference - 1:+.2%} |"
                    for s, v in self.rows))


@dataclass
class CaseResult:
    name: str
    checks: list[Check]
    text: str = ""  # findings in words, measured numbers only
    figures: tuple[str, ...] = ()
    rate: str = ""  # the observed mesh-convergence rate where it applies
    comparisons: list[Comparison] = field(default_factory=list)


def markdown(results: list[CaseResult]) -> str:
    parts = ["| case | checks | passed |\n|---|---|---|"]
    for r in results:
        parts.append(f"| {r.name} | {len(r.checks)} | "
                     f"{sum(c.passed for c in r.checks)}/{len(r.checks)} |")
    for r in results:
        parts.append(f"\n### {r.name}\n")
        parts.append("| quantity | reference | computed | error | tolerance | pass |\n"
                     "|---|---|---|---|---|---|")
        for c in r.checks:
            kind = "" if c.relative else " (abs)"
            parts.append(f"| {c.quantity} | {c.reference:.8g} | {c.computed:.8g} | "
                         f"{c.error:.2e}{kind} | {c.tolerance:.0e} | "
                         f"{'pass' if c.passed else '**FAIL**'} |")
        notes = [c.note for c in r.checks if c.note]
        if r.rate:
            parts.append(f"\nObserved mesh-convergence order (from three meshes): {r.rate}.")
        for comparison in r.comparisons:
            parts.append(f"\n{comparison.text}\n\n{comparison.table()}")
        if r.text:
            parts.append("\n" + r.text)
        if notes:
            parts.append("\nNotes: " + "; ".join(dict.fromkeys(notes)) + ".")
        for fig in r.figures:
            parts.append(f"\n![{fig}](validation/{fig})")
    return "\n".join(parts)


def write(results: list[CaseResult], out: Path, docs: Path | None, quick: bool) -> str:
    """validation.json in out and, with docs, the report between its markers and the figures
    in validation/ beside it; returns the report's markdown."""
    text = markdown(results)
    (out / "validation.json").write_text(json.dumps(
        {"quick": quick, "cases": [{"name": r.name, "checks": [c.row() for c in r.checks],
                                    "comparisons": [asdict(c) for c in r.comparisons],
                                    "rate": r.rate} for r in results]}, indent=1))
    if docs:
        figures = docs.parent / "validation"
        figures.mkdir(exist_ok=True)
        for r in results:
            for fig in r.figures:
                (figures / fig).write_bytes((out / fig).read_bytes())
        from fsi.report.scripts import replace_generated

        replace_generated(docs, "validation", text)
    return text


def plot_wall_shapes(path: Path, curves, H) -> None:
    """Wall position y/H against x/H; curves are (X, deflection, label, matplotlib style)."""
    from fsi.report.plots import finish, pyplot

    fig, ax = pyplot().subplots(figsize=(6.4, 3.6))
    for X, d, label, style in curves:
        ax.plot(X / H, 1 - d / H, label=label, **style)
    ax.set_ylabel("wall position y / H")
    finish(fig, [ax], path, "x / H", legend_size=7)
