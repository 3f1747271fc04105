"""`report.md`: the reproduction's run, solver table, tables, figures and §4.3 findings."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from atepomdp.report import findings as fnd
from atepomdp.report.comparison import dissertation_table, side_by_side_markdown
from atepomdp.report.tables import results_table

DISSERTATION_TABLES = {
    ("sample", "random"): "4.1",
    ("sample", "arranged"): "4.2",
    ("5x5a", "random"): "4.3",
    ("5x5b", "random"): "4.4",
    ("5x5c", "random"): "4.5",
    ("5x5a", "arranged"): "4.6",
    ("5x5b", "arranged"): "4.7",
    ("5x5c", "arranged"): "4.8",
    ("6x6", "random"): "4.9",
    ("7x7", "random"): "4.10",
    ("6x6", "arranged"): "4.11",
    ("7x7", "arranged"): "4.12",
}


@dataclass
class ReportInputs:
    """Everything report.md shows; paths are relative to the results folder."""

    results: pd.DataFrame
    episodes: int
    seed: int
    costs: list[int]
    solver: pd.DataFrame
    tables: dict[tuple[str, str], dict[str, str]] = field(default_factory=dict)
    figures: list[tuple[str, str]] = field(default_factory=list)
    pictures: list[tuple[str, str]] = field(default_factory=list)
    models: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def report_markdown(inputs: ReportInputs) -> str:
    """The whole report as Markdown text (deterministic: no clock, no host names)."""
    out = ["# Reproduction of chapter 4: intention inference with ATE-POMDPs", ""]
    layouts = list(dict.fromkeys(inputs.results["layout"]))
    out += [
        f"Layouts: {', '.join(layouts)}. Episodes per configuration: {inputs.episodes}. "
        f"Seed: {inputs.seed}. Collision costs of the sweep: "
        f"{', '.join(map(str, inputs.costs))}. The tables use c = 1 (the dissertation's).",
        "",
        "σ is the population standard deviation over the episodes (ddof = 0), as in the "
        "dissertation's tables. Per-episode results: `episodes.csv`; sweep: `sweep.csv`.",
        "",
    ]
    out += [f"- {note}" for note in inputs.notes]
    out += ["", "## Solved models", ""]
    out += _solver_section(inputs.solver)
    out += ["", "## Sample gridworld against the dissertation (tables 4.1 and 4.2)", ""]
    tables = fnd.load_dissertation_tables()
    for order in ("random", "arranged"):
        if ((inputs.results["layout"] == "sample") & (inputs.results["order"] == order)).any():
            ours = results_table(inputs.results, "sample", order)
            theirs = dissertation_table(tables, "sample", order)
            number = DISSERTATION_TABLES[("sample", order)]
            out.append(
                side_by_side_markdown(ours, theirs, f"Sample, {order} order vs table {number}")
            )
    out += ["## Findings of §4.3", ""]
    out += _findings_section(inputs.results, tables)
    out += ["", "## Resets of the ATE robots", ""]
    out += _resets_section(inputs.results)
    out += ["", "## Tables", ""]
    for (layout, order), files in inputs.tables.items():
        number = DISSERTATION_TABLES.get((layout, order), "")
        links = ", ".join(f"[{kind}]({path})" for kind, path in files.items())
        out.append(f"- {layout}, {order} order (dissertation table {number}): {links}")
    out += ["", "## Figures", ""]
    for title, path in inputs.figures:
        out += [f"### {title}", "", f"![{title}]({path})", ""]
    if inputs.pictures:
        out += ["## Gridworlds", ""]
        out += [f"- {name}: ![{name}]({path})" for name, path in inputs.pictures]
        out.append("")
    if inputs.models:
        out += [
            "## Model files",
            "",
            f"{len(inputs.models)} files in `models/` (the generated "
            "`.POMDP` files with the solver's `.alpha` and `.pg`).",
            "",
        ]
    return "\n".join(out).rstrip() + "\n"


def _solver_section(solver: pd.DataFrame) -> list[str]:
    """Per-layout totals, then the D models and every checked or grid-solved model."""
    if solver.empty:
        return ["No models were solved (no ATE-POMDP team in this run)."]
    lines = [
        "Each model was built, written and solved by the vendored pomdp-solve through the "
        "cache: exact incremental pruning within the per-model budget, else the grid method "
        "seeded with every belief the robot can start from (`seconds` then includes the "
        "exact attempt). `check` is the largest |V_grid(b) − V_exact(b)| over those beliefs, "
        "computed for the largest model of each perspective where exact incprune finished. "
        "Every model is in `solver.csv`.",
        "",
        "| layout | variant | models | incprune | grid | vectors (max) | seconds (sum) "
        "| largest check |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for (layout, variant), part in solver.groupby(["layout", "variant"], sort=False):
        methods = part["method"].value_counts()
        check = part["check"].dropna()
        lines.append(
            f"| {layout} | {variant} | {len(part)} | {methods.get('incprune', 0)} | "
            f"{methods.get('grid', 0)} | {part['vectors'].max()} | {part['seconds'].sum():.1f} "
            f"| {_fmt(float(check.abs().max())) if len(check) else ''} |"
        )
    shown = solver[
        (solver["variant"] == "D") | solver["check"].notna() | (solver["method"] == "grid")
    ]
    lines += ["", "D models, and S models checked or solved by the grid method:", ""]
    columns = list(solver.columns)
    lines.append("| " + " | ".join(columns) + " |")
    lines.append("|" + "---|" * len(columns))
    for row in shown.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    return lines


def _fmt(value: object) -> str:
    """A solver-table cell."""
    if isinstance(value, float):
        return "" if pd.isna(value) else f"{value:.3g}"
    return str(value)


def _findings_section(results: pd.DataFrame, tables: pd.DataFrame) -> list[str]:
    """Each finding's verdict on our numbers and on the dissertation's, with the cases."""
    ours = fnd.summarise_results(results)
    pairs = set(zip(ours["layout"], ours["order"], strict=True))
    theirs_all = fnd.summarise_dissertation(tables)
    keep = [
        (layout, order) in pairs
        for layout, order in zip(theirs_all["layout"], theirs_all["order"], strict=True)
    ]
    theirs = theirs_all[keep]
    lines = [
        "Each finding is tested on the same cases with our numbers and with the "
        "dissertation's transcribed tables (same code), so a difference in verdict is a "
        "difference in the numbers. Cost findings use eq. 4.1 with the c = 1 tables.",
        "",
        "| finding | this reproduction | dissertation's numbers |",
        "|---|---|---|",
    ]
    details = []
    for finding in fnd.FINDINGS:
        a, b = finding.test(ours), finding.test(theirs)
        lines.append(f"| {finding.claim} | **{fnd.verdict(a)}** | {fnd.verdict(b)} |")
        theirs_by = {c.where: c for c in b}
        details += [
            f"### {finding.claim}",
            "",
            f"Ours: **{fnd.verdict(a)}**; dissertation: {fnd.verdict(b)}.",
            "",
        ]
        for case in a:
            other = theirs_by.get(case.where)
            tail = f" — dissertation: {other.detail}" if other else ""
            mark = "yes" if case.holds else "no"
            details.append(f"- {case.where}: {mark}; {case.detail}{tail}")
        details.append("")
    return [*lines, "", *details]


def _resets_section(results: pd.DataFrame) -> list[str]:
    """Mean resets per episode of each ATE team (the robot re-initialised its model)."""
    ate = results[results["team"].isin(["ate-d", "ate-s"])]
    if ate.empty:
        return ["No ATE-POMDP team in this run."]
    episodes = ate.drop_duplicates(["layout", "order", "team", "belief", "episode"])
    means = episodes.groupby(["layout", "order", "team", "belief"], sort=False)["resets"].mean()
    lines = [
        "A reset: the person was not where the robot's model assumed (an impossible "
        "observation), so the robot loaded the model of the person's true perspective "
        "(SPEC §7). Mean resets per episode:",
        "",
        "| layout | order | team | belief | resets |",
        "|---|---|---|---|---:|",
    ]
    for (layout, order, team, belief), value in means.items():
        lines.append(f"| {layout} | {order} | {team} | {belief} | {value:.2f} |")
    return lines


def relative(path: Path, root: Path) -> str:
    """A path as report.md links it (relative, forward slashes)."""
    return Path(path).relative_to(root).as_posix()
