"""Write the results folder: tables, figures, layout pictures, model files and report.md.

Every file goes through a temporary name and a rename, so an interrupted run leaves
no half-written output. Files written from the same numbers have the same bytes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from atepomdp import _io
from atepomdp._lifetime import worker_count, worker_pool
from atepomdp.experiment.sweep import equation_lines, simulated_curves
from atepomdp.report.data import (
    COST_FIGURES,
    DISSERTATION_TABLES,
    TOTAL_TIME_FIGURES,
    load_dissertation_tables,
)
from atepomdp.report.document import ReportInputs, relative, report_markdown
from atepomdp.report.fidelity import fidelity_cells
from atepomdp.report.figures import cost_figure, fidelity_figure, total_time_figure
from atepomdp.report.pictures import layout_pictures
from atepomdp.report.tables import results_table, to_csv, to_latex, to_markdown
from atepomdp.report.verdict_spread import verdict_spread

if TYPE_CHECKING:
    from atepomdp.experiment.appendix_b import AppendixB

_FLOATS = "%.6g"  # the CSVs' float format: fixed, so the same numbers give the same bytes


def write_tables(out: Path, results: pd.DataFrame) -> dict[tuple[str, str], dict[str, str]]:
    """Per layout and order the table as CSV, Markdown and LaTeX; returns their paths."""
    written: dict[tuple[str, str], dict[str, str]] = {}
    pairs = list(dict.fromkeys(zip(results["layout"], results["order"], strict=True)))
    for layout, order in pairs:
        table = results_table(results, layout, order)
        number = DISSERTATION_TABLES.get((layout, order), "")
        title = f"{layout} gridworld, {order} order (cf. table {number})"
        stem = out / "tables" / f"{layout}-{order}"
        stem.parent.mkdir(parents=True, exist_ok=True)
        files = {
            "csv": (stem.with_suffix(".csv"), to_csv(table)),
            "md": (stem.with_suffix(".md"), to_markdown(table, title)),
            "tex": (stem.with_suffix(".tex"), to_latex(table, title, f"tab:{layout}-{order}")),
        }
        for path, text in files.values():
            _io.write_text(path, text)
        written[(layout, order)] = {k: relative(p, out) for k, (p, _) in files.items()}
    return written


#: one figure or picture set to draw: the function and its arguments (it returns its files)
Drawing = tuple[Callable[..., Any], tuple[Any, ...]]


def _draw(drawing: Drawing) -> list[Path]:
    """Draw one figure or picture set; the files it wrote."""
    draw, args = drawing
    made = draw(*args)
    return [Path(p) for p in made] if isinstance(made, list) else [Path(made)]


def draw_all(drawings: Sequence[Drawing], jobs: int = 1) -> list[list[Path]]:
    """Every drawing's files, in order; with ``jobs`` > 1 drawn by that many worker
    processes (matplotlib draws on one core; the figures do not depend on each other),
    and the files they wrote are recorded here as if this process had written them."""
    if worker_count(jobs) <= 1 or len(drawings) <= 1:
        return [_draw(d) for d in drawings]
    with worker_pool(jobs) as pool:
        drawn = list(pool.map(_draw, drawings))
    _io.record_written([path for paths in drawn for path in paths])
    return drawn


def write_report(
    out: Path,
    results: pd.DataFrame,
    sweep_results: pd.DataFrame,
    *,
    episodes: int,
    seed: int,
    costs: list[int],
    solver: pd.DataFrame,
    model_files: list[Path],
    appendix_b: AppendixB | None = None,
    location: pd.DataFrame | None = None,
    location_note: str = "",
    fidelity: pd.DataFrame | None = None,
    fidelity_episodes: int | None = None,
    timing: pd.DataFrame | None = None,
    jobs: int = 1,
) -> Path:
    """Write every output of `make reproduce` into `out`; returns report.md's path.

    ``fidelity`` holds the episodes compared cell by cell with the dissertation's tables
    (default: ``results``), ``fidelity_episodes`` their number per configuration;
    ``timing`` is the timing study's frame, when it ran; ``jobs`` processes draw the
    figures."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _io.write_csv(out / "episodes.csv", results, _FLOATS)
    curves = simulated_curves(results, sweep_results, costs)
    lines = equation_lines(results, costs)
    sweep = curves.merge(
        lines.rename(columns={"total_time": "eq41_total_time", "collisions": "eq41_slope"}),
        on=["layout", "order", "team", "belief", "collision_cost"],
        how="left",
    )
    _io.write_csv(out / "sweep.csv", sweep, _FLOATS)
    _io.write_csv(out / "solver.csv", solver, _FLOATS)
    inputs = ReportInputs(
        results=results,
        episodes=episodes,
        seed=seed,
        costs=costs,
        solver=solver,
        appendix_b=appendix_b,
        location=location,
        location_note=location_note,
    )
    if location is not None:
        _io.write_csv(out / "location.csv", location, _FLOATS)
    compared = results if fidelity is None else fidelity
    inputs.fidelity_episodes = episodes if fidelity_episodes is None else fidelity_episodes
    inputs.fidelity = compared
    dissertation = load_dissertation_tables()
    inputs.cells = fidelity_cells(compared, dissertation)
    inputs.verdict_spread = verdict_spread(compared, dissertation, seed=seed)
    _io.write_csv(out / "fidelity.csv", inputs.cells, _FLOATS)
    if timing is not None:
        inputs.timing = timing
        _io.write_csv(out / "timing.csv", timing, _FLOATS)
    inputs.tables = write_tables(out, results)
    figures = out / "figures"
    shown = list(dict.fromkeys(results["layout"]))
    drawings: list[Drawing] = [
        (fidelity_figure, (inputs.cells, figures / "fidelity-z.png", inputs.fidelity_episodes))
    ]
    for layout in shown:
        number = TOTAL_TIME_FIGURES.get(layout, "x")
        path = figures / f"fig{number}-{layout}-total-time.png"
        drawings.append((total_time_figure, (results, layout, path)))
    for layout in shown:
        number = COST_FIGURES.get(layout, "x")
        path = figures / f"fig{number}-{layout}-collision-cost.png"
        drawings.append((cost_figure, (curves, lines, layout, path)))
    drawings += [(layout_pictures, (layout, out / "layouts")) for layout in shown]
    drawn = iter(draw_all(drawings, jobs))
    inputs.fidelity_figure = relative(next(drawn)[0], out)
    for layout in shown:
        inputs.figures.append(
            (
                f"Figure {TOTAL_TIME_FIGURES.get(layout, '')}: {layout}, average total time",
                relative(next(drawn)[0], out),
            )
        )
    for layout in shown:
        inputs.figures.append(
            (
                f"Figure {COST_FIGURES.get(layout, '')}: {layout}, total time "
                "against collision cost",
                relative(next(drawn)[0], out),
            )
        )
    for _ in shown:
        for picture in next(drawn):
            inputs.pictures.append((picture.stem, relative(picture, out)))
    for source in model_files:
        source = Path(source)
        if source.resolve().is_relative_to(out.resolve()):
            inputs.models.append(relative(source.resolve(), out.resolve()))
            continue
        target = out / "models" / source.name
        _io.copy_file(source, target)
        inputs.models.append(relative(target, out))
    report = out / "report.md"
    _io.write_text(report, report_markdown(inputs))
    return report
