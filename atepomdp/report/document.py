"""`report.md`: the reproduction's run, solver table, tables, figures and §4.3 findings,
the full-model teams against the per-perspective ones, Appendix B and location
observations."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from atepomdp.ate.planning import FULL_EXACT_BUDGET_SECONDS, FULL_EXACT_MAX_STATES
from atepomdp.report.data import DISSERTATION_TABLES, dissertation_table, load_dissertation_tables
from atepomdp.report.departures import (
    DEPARTURES,
    LAYOUT_CONFIDENCE,
    Departure,
    departures_in_sum,
    distance_readings,
    headline_over_placements,
    load_distance_readings,
    load_distance_readings_cells,
    load_distance_readings_placed,
    load_fidelity_seeds,
    load_placement_bounds,
    placement_bounds,
    timing_finding,
    unexplained,
)
from atepomdp.report.fidelity import (
    WITHIN,
    FindingCases,
    cell_label,
    finding_cases,
    shares,
    verdicts,
    verdicts_with_theirs_in,
    z_text,
)
from atepomdp.report.findings import verdict
from atepomdp.report.summaries import episode_means, summarise_results
from atepomdp.report.tables import results_table, side_by_side_markdown
from atepomdp.simulation import teams

if TYPE_CHECKING:
    from atepomdp.experiment.appendix_b import AppendixB
    from atepomdp.report.verdict_spread import VerdictSpread

# full team -> its per-perspective twin
PER_PERSPECTIVE = {t.name: t.twin for t in teams.teams(lambda t: t.twin is not None)}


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
    appendix_b: AppendixB | None = None
    location: pd.DataFrame | None = None  # the location-observation study, once there
    location_note: str = ""  # why there is no study table, when there is none
    fidelity: pd.DataFrame | None = None  # the episodes compared with the tables
    fidelity_episodes: int = 20
    cells: pd.DataFrame | None = None  # `fidelity_cells` of those episodes
    fidelity_figure: str = ""  # the z-score heat map
    timing: pd.DataFrame | None = None  # the timing study, when it ran
    verdict_spread: VerdictSpread | None = None  # the verdicts on reruns of the episodes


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
    out += ["", "## Solved models", ""]
    out += _solver_section(inputs.solver)
    out += ["", "## Sample gridworld against the dissertation (tables 4.1 and 4.2)", ""]
    tables = load_dissertation_tables()
    for order in ("random", "arranged"):
        if ((inputs.results["layout"] == "sample") & (inputs.results["order"] == order)).any():
            ours = results_table(inputs.results, "sample", order)
            theirs = dissertation_table(tables, "sample", order)
            number = DISSERTATION_TABLES[("sample", order)]
            out.append(
                side_by_side_markdown(ours, theirs, f"Sample, {order} order vs table {number}")
            )
    found = finding_cases(inputs.results, tables)
    compared = inputs.fidelity if inputs.fidelity is not None else inputs.results
    compared_found = found if compared is inputs.results else finding_cases(compared, tables)
    out += ["## Fidelity: this reproduction against the dissertation's tables", ""]
    out += _fidelity_section(inputs, compared_found, compared)
    out += ["", "## The timing of a certain robot: D's totals and the last-task race", ""]
    out += _timing_section(inputs.timing, tables)
    out += ["", "## Findings of §4.3", ""]
    out += _findings_section(found)
    out += ["", "## Resets of the ATE robots", ""]
    out += _resets_section(inputs.results)
    out += ["", "## Full single model against the per-perspective models", ""]
    out += _full_models_section(inputs.results, inputs.solver)
    out += ["", "## Appendix B", ""]
    out += _appendix_b_section(inputs.appendix_b)
    out += ["", "## Location observations", ""]
    out += _location_section(inputs.location, inputs.location_note)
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
        "cache: exact incremental pruning while its forecast cost fits the per-model budget, "
        "else the grid method seeded with every belief the robot can start from (`seconds` "
        "then includes the exact attempt). The forecast counts work instead of timing it: "
        "after each exact epoch, the vector counts so far give the work done (vectors × "
        "states × actions per epoch) and the work to come (the sets growing on, ever more "
        "slowly, up to the horizon), in seconds through one constant measured on this "
        "machine; the run is stopped as soon as the forecast exceeds the budget, so "
        "identical runs decide alike whatever the machine's load. The budget is small "
        "because the grid's values and actions equal the exact ones at every belief the "
        "robots can meet (`scripts/check_grid_agreement.py` compares them on a results "
        "folder). `predicted` is the largest forecast "
        "while the run lasted, `decision` what the rule made of it, `exact_epochs` the "
        "exact epochs run, `exact_seconds` their wall time, `miss` a run forecast to fit "
        "that did not finish (stopped by a wall-clock guard far beyond the budget, or by a "
        "solver limit), `reason` the rule's line. `check` is the largest "
        "|V_grid(b) − V_exact(b)| over those beliefs, computed for the largest model of "
        "each perspective where exact incprune finished. Every model is in `solver.csv`.",
        "",
        *_decision_counts(solver),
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
    full_s = (solver["perspective"] == "full") & (solver["variant"] == "S")
    shown = solver[
        ((solver["variant"] == "D") | solver["check"].notna() | (solver["method"] == "grid"))
        & ~full_s
    ]
    lines += [
        "",
        "D models, and S models checked or solved by the grid method (the full S models, "
        "one per remaining-task set, are summed up in the full-model section):",
        "",
    ]
    columns = list(solver.columns)
    lines.append("| " + " | ".join(columns) + " |")
    lines.append("|" + "---|" * len(columns))
    for row in shown.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    return lines


def _decision_counts(solver: pd.DataFrame) -> list[str]:
    """The exact-or-grid rule's decisions in a sentence: exact, stopped, not tried, misses."""
    if not {"decision", "predicted", "miss", "exact_seconds"} <= set(solver.columns):
        return []
    grid = solver["decision"] == "grid"
    miss = solver["miss"].astype(str).str.lower().eq("true")
    untried = grid & solver["predicted"].isna()
    stopped = grid & ~untried & ~miss
    spent = float(solver.loc[stopped, "exact_seconds"].sum())
    misses = int(miss.sum())
    return [
        f"Of the {len(solver)} models, {int((~grid).sum())} were solved exactly and "
        f"{int(grid.sum())} by the grid: {int(stopped.sum())} stopped by the forecast "
        f"({spent:.1f} s of exact epochs in all), {int(untried.sum())} not tried (full "
        f"models of more than {FULL_EXACT_MAX_STATES} states), and {misses} "
        f"{'miss' if misses == 1 else 'misses'} (exact runs forecast to fit that the "
        "guard or a solver limit stopped).",
        "",
    ]


def _fmt(value: object) -> str:
    """A solver-table cell."""
    if isinstance(value, float):
        return "" if pd.isna(value) else f"{value:.3g}"
    return str(value)


def _findings_section(found: list[FindingCases]) -> list[str]:
    """Each finding's verdict on our numbers and on the dissertation's, with the cases."""
    lines = [
        "Each finding is tested on the same cases with our numbers and with the "
        "dissertation's transcribed tables (same code), so a difference in verdict is a "
        "difference in the numbers. Cost findings use eq. 4.1 with the c = 1 tables.",
        "",
        "| finding | this reproduction | dissertation's numbers |",
        "|---|---|---|",
    ]
    details = []
    for finding, a, b in found:
        lines.append(f"| {finding.claim} | **{verdict(a)}** | {verdict(b)} |")
        theirs_by = {c.where: c for c in b}
        details += [
            f"### {finding.claim}",
            "",
            f"Ours: **{verdict(a)}**; dissertation: {verdict(b)}.",
            "",
        ]
        for case in a:
            other = theirs_by.get(case.where)
            tail = f" — dissertation: {other.detail}" if other else ""
            mark = "yes" if case.holds else "no"
            details.append(f"- {case.where}: {mark}; {case.detail}{tail}")
        details.append("")
    return [*lines, "", *details]


def _fidelity_section(
    inputs: ReportInputs, found: list[FindingCases], compared: pd.DataFrame
) -> list[str]:
    """Every cell's z, the shares within 2 SE, the heat map, the verdicts (of the findings
    ``found`` on the ``compared`` episodes), why those that differ differ, and the
    remaining departures with what the evidence shows."""
    cells = inputs.cells
    if cells is None or cells.empty:
        return ["No cell of the dissertation's tables was run."]
    judged = verdicts(found)
    n = inputs.fidelity_episodes
    overall = shares(cells).iloc[0]
    plain = cells[cells["team"].isin(["none", "human"])]
    inside_plain = int((plain["z"].abs() <= WITHIN).sum())
    exact = sum(a == b for _, a, b in judged)
    kinds = sum(a.split(" (")[0] == b.split(" (")[0] for _, a, b in judged)
    lines = [
        "A cell is one mean of tables 4.1–4.12 that the teams' rules decide: every team's "
        "total time, and every robot team's collisions and robot thinking time. Its z is "
        "the difference of the means over the standard error of that difference from both "
        f"sides' σ and episode counts (ours: {n} episodes per configuration; the "
        "dissertation's: 20), so |z| ≤ 2 is a difference sampling alone explains about 95% "
        "of the time. `atepomdp reproduce --fidelity-episodes N` reruns the comparison with "
        "N episodes per configuration (the tables keep theirs), `make fidelity` with 300: "
        "with more of our episodes a cell that stays outside 2 SE is a departure of the "
        "rules, not noise. Every cell is in `fidelity.csv`.",
        "",
        f"**{int(overall['within'])} of {int(overall['cells'])} cells "
        f"({overall['share']:.0%}) lie within 2 SE** ({n} episodes); None and Human "
        f"(geometry alone): {inside_plain} of {len(plain)}. Of the {len(judged)} §4.3 "
        f"findings, the verdict on our numbers is the verdict on the dissertation's own for "
        f"**{exact}** (the same verdict and the same count of cases) and has the same kind "
        f"(holds / partly / does not hold) for {kinds}.{_faithful_bar(inputs.verdict_spread)}",
        "",
    ]
    for by, title in (("team", "team"), ("layout", "layout"), ("metric", "metric")):
        part = shares(cells, by)
        lines += [f"| {title} | within 2 SE | cells | share |", "|---|---:|---:|---:|"]
        for key, row in part.iterrows():
            lines.append(
                f"| {key} | {int(row['within'])} | {int(row['cells'])} | {row['share']:.0%} |"
            )
        lines.append("")
    if inputs.fidelity_figure:
        lines += [f"![z-scores of every cell]({inputs.fidelity_figure})", ""]
    lines += [
        "### How sure the layouts are",
        "",
        "The dissertation's figures are lost; every layout but Sample is reconstructed from "
        "the tables (the None and Human rows exactly, then every other cell by "
        "`scripts/fit_layouts.py`; docs/layouts.md has the candidates and their scores).",
        "",
    ]
    for layout in dict.fromkeys(cells["layout"]):
        lines.append(f"- {layout}: {LAYOUT_CONFIDENCE.get(layout, 'a layout of its own.')}")
    outside = cells[cells["z"].abs() > WITHIN]
    groups = _departure_groups(outside)
    lines += ["", *_differing_verdicts(found, compared, cells, outside, groups)]
    lines += _verdict_spread_section(inputs.verdict_spread, n)
    lines += ["", "### Remaining departures", ""]
    bounds, readings = load_placement_bounds(), load_distance_readings()
    placed, placed_cells = load_distance_readings_placed(), load_distance_readings_cells()
    rest = outside.drop(index=[i for _, mine in groups for i in mine.index])
    lines += departures_in_sum(cells, groups, rest, bounds, placed_cells)
    if not outside.empty:
        lines += headline_over_placements(cells, load_fidelity_seeds())
    for departure, mine in groups:
        lines += [f"**{departure.title}** ({len(mine)} cells: {_cell_list(mine)}).", ""]
        lines += [departure.evidence, ""]
        if departure.readings and (
            read := distance_readings(departure.readings, readings, cells, placed, placed_cells)
        ):
            lines += [read, ""]
        if bound := placement_bounds(mine, bounds):
            lines += [bound, ""]
    if not rest.empty:
        lines += [f"**Other cells** ({len(rest)}: {_cell_list(rest)}).", "", unexplained(), ""]
    if outside.empty:
        lines += ["None: every cell lies within 2 SE.", ""]
    lines += [
        "### Every cell",
        "",
        "| table | layout | order | cell | ours (mean ± σ) | dissertation (mean ± σ) | z |",
        "|---|---|---|---|---:|---:|---:|",
    ]
    for row in cells.itertuples(index=False):
        mark = "**" if abs(row.z) > WITHIN else ""
        lines.append(
            f"| {row.table} | {row.layout} | {row.order} | "
            f"{cell_label(row.team, row.belief, row.metric)} | {row.ours:.2f} ± {row.ours_sd:.2f}"
            f" | {row.theirs:.2f} ± {row.theirs_sd:.2f} | {mark}{z_text(row.z)}{mark} |"
        )
    return lines


def _departure_groups(outside: pd.DataFrame) -> list[tuple[Departure, pd.DataFrame]]:
    """The departures that have cells outside 2 SE, each with its cells (a cell belongs to
    the first group that covers it)."""
    groups = []
    covered = pd.Series(False, index=outside.index)
    for departure in DEPARTURES:
        mine = outside[departure.covers(outside) & ~covered]
        covered |= departure.covers(outside)
        if not mine.empty:
            groups.append((departure, mine))
    return groups


def _differing_verdicts(
    found: list[FindingCases],
    compared: pd.DataFrame,
    cells: pd.DataFrame,
    outside: pd.DataFrame,
    groups: list[tuple[Departure, pd.DataFrame]],
) -> list[str]:
    """Each finding whose verdict differs, tested again with the dissertation's means in
    our departing cells (one group at a time, then all), then in every compared cell."""
    differing = [(f, verdict(a), verdict(b)) for f, a, b in found if verdict(a) != verdict(b)]
    lines = ["### Why verdicts differ", ""]
    if not differing:
        return [*lines, "Every verdict is the dissertation's.", ""]
    summary = summarise_results(compared)
    chosen = [f for f, _, _ in differing]
    by_group = [
        (departure.title, verdicts_with_theirs_in(summary, mine, chosen))
        for departure, mine in groups
    ]
    departing = verdicts_with_theirs_in(summary, outside, chosen)
    every = verdicts_with_theirs_in(summary, cells, chosen)
    lines += [
        "Each finding whose verdict differs is tested again on our numbers with the "
        "dissertation's means put in our cells: in the cells outside 2 SE of one group of "
        "the departures below, in all of them, and in every cell the tables compare. A "
        "verdict that then becomes the dissertation's differs because of those cells; one "
        "that needs every cell differs by cells within 2 SE as well (sampling, at 20 "
        "episodes); one that still differs rests on numbers that are not cells (such as "
        "the robot's tasks).",
        "",
        "| finding | ours | one group of departing cells enough | all departing cells | "
        "every cell | dissertation's |",
        "|---|---|---|---|---|---|",
    ]
    for i, (finding, ours, theirs) in enumerate(differing):
        enough = [title for title, found_with in by_group if found_with[i] == theirs]
        lines.append(
            f"| {finding.claim} | {ours} | {'; '.join(enough) or '—'} | {departing[i]} | "
            f"{every[i]} | {theirs} |"
        )
    return [*lines, ""]


def _faithful_bar(spread: VerdictSpread | None) -> str:
    """The headline's second sentence: what a faithful reproduction would match."""
    if spread is None:
        return ""
    faithful = spread.faithful_matches
    return (
        " A reproduction whose every configuration had the dissertation's own numbers "
        f"would match {faithful.mean():.1f} of {len(spread.findings)} on average, and 10 or "
        f"more in {np.mean(faithful >= 10):.0%} of reruns (see How sure the verdicts are)."
    )


def _verdict_spread_section(spread: VerdictSpread | None, episodes: int) -> list[str]:
    """How often reruns of our episodes, and of episodes with the dissertation's numbers,
    give each verdict: which differences are the rules' and which the episodes'."""
    lines = ["### How sure the verdicts are", ""]
    if spread is None:
        return [*lines, "Not computed for this report.", ""]
    ours, faithful = spread.ours_matches, spread.faithful_matches
    low, high = np.percentile(faithful, [5, 95])
    lines += [
        "A verdict counts the cases that hold, and two verdicts match only with the same "
        f"count, so a verdict moves with the episodes. Each configuration's episodes were "
        f"drawn again with replacement, {spread.draws} times (`atepomdp.report."
        f"verdict_spread`): ours as they are ({episodes} per configuration), and ours moved "
        "and scaled to the dissertation's mean and σ of each configuration and metric, "
        "20 drawn as it ran: a reproduction whose every configuration had the "
        "dissertation's numbers, the episodes keeping our shape (a team's total time and "
        "collisions stay tied as in one episode).",
        "",
        f"Such a faithful reproduction matches the dissertation's verdicts in "
        f"**{faithful.mean():.1f} of {len(spread.findings)}** on average ({low:.0f} to "
        f"{high:.0f} in 90% of reruns; 10 or more in {np.mean(faithful >= 10):.0%}), so the "
        f"count of matching verdicts is read against that, not against "
        f"{len(spread.findings)}. That bar flatters: it takes the dissertation's printed "
        "numbers for the truth, though they are a draw of 20 episodes as well; two faithful "
        f"reruns, both drawn around the same numbers, share {spread.faithful_pairs:.1f} "
        f"verdicts on average. Ours match in {ours.mean():.1f} on average (10 or more in "
        f"{np.mean(ours >= 10):.0%}).",
        "",
        "| finding | ours | dissertation's | reruns of ours giving ours | giving the "
        "dissertation's | a faithful reproduction giving the dissertation's |",
        "|---|---|---|---:|---:|---:|",
    ]
    for f in spread.findings:
        lines.append(
            f"| {f.claim} | {f.ours} | {f.theirs} | {f.ours_again:.0%} | {f.ours_theirs:.0%} "
            f"| {f.faithful:.0%} |"
        )
    rules = [f for f in spread.findings if f.ours_theirs <= 0.05 and f.faithful >= 0.5]
    luck = [f for f in spread.findings if f.faithful < 0.5]
    lines.append("")
    if rules:
        lines.append(
            f"{len(rules)} differ{'s' if len(rules) == 1 else ''} by the rules: our "
            "episodes give the dissertation's verdict in at most 5% of reruns, a faithful "
            "reproduction in half or more ("
            + "; ".join(
                f"{f.claim[:-1]}: {f.ours_theirs:.0%} against {f.faithful:.0%}" for f in rules
            )
            + "). Why verdicts differ (above) and the departures (below) say which cells "
            "make them differ."
        )
        lines.append("")
    if luck:
        lines.append(
            f"On {len(luck)} the dissertation's own verdict comes out "
            "in fewer than half the reruns even with its own numbers ("
            + "; ".join(f"{f.claim[:-1]}: {f.faithful:.0%}" for f in luck)
            + "): there the verdict is as much the draw of 20 episodes as of the rules, and a "
            "difference proves little."
        )
    return lines


def _cell_list(cells: pd.DataFrame) -> str:
    """Cells as `4.6 Distance collisions 0.00 vs 1.30 (z −6.5)`, semicolon-separated."""
    return "; ".join(
        f"{row.table} {cell_label(row.team, row.belief, row.metric)} {row.ours:.2f} vs "
        f"{row.theirs:.2f} (z {z_text(row.z)})"
        for row in cells.itertuples(index=False)
    )


def _timing_section(timing: pd.DataFrame | None, tables: pd.DataFrame) -> list[str]:
    """The timing study's table beside the dissertation's Sample numbers, and why no
    timing gives all of them."""
    if timing is None or timing.empty:
        return ["Not run (Sample is not among this run's layouts)."]
    lines = [
        "When does a robot that acts only with certainty act? The dissertation's D columns "
        "on Sample have total = robot thinking + robot acting + 1 in both orders "
        "(19.8 = 7.0 + 11.8 + 1, 19.0 = 6.4 + 11.6 + 1), S's have no such step "
        "(18.0 = 6.4 + 11.6), and all 40 b_partial D episodes and 20 S episodes split the "
        "tasks 2/2. Each timing the text allows (`--timing`; `atepomdp.simulation.robots."
        "ate.TIMINGS`) on the same episodes; *extra* is the mean of total − robot thinking − "
        "robot acting, *even* the share of 2/2 splits, *20/20* the chance of 20 even "
        "splits in 20 episodes (even²⁰).",
        "",
        "| timing | team | order | thinking | total | extra | even | 20/20 |",
        "|---|---|---|---:|---:|---:|---:|---:|",
    ]
    for row in _dissertation_timing(tables):
        lines.append(row)
    for row in timing.itertuples(index=False):
        lines.append(
            f"| {row.timing} | {teams.get(row.team).short} {row.belief} | {row.order} | "
            f"{row.thinking:.2f} ± {row.thinking_sd:.2f} | {row.total:.2f} ± {row.total_sd:.2f} "
            f"| {row.extra:.2f} | {row.even:.3f} | {row.even**20:.3f} |"
        )
    lines += ["", timing_finding(timing)]
    return lines


def _dissertation_timing(tables: pd.DataFrame) -> list[str]:
    """The dissertation's rows of the timing table (tables 4.1 and 4.2)."""
    rows = []
    means = tables[(tables["layout"] == "sample") & (tables["statistic"] == "mean")]
    sds = tables[(tables["layout"] == "sample") & (tables["statistic"] == "sd")]
    for team, order in (("ate-d", "random"), ("ate-d", "arranged"), ("ate-s", "random")):

        def value(
            frame: pd.DataFrame, mate: str, metric: str, team: str = team, order: str = order
        ) -> float:
            """One transcribed cell."""
            chosen = frame[
                (frame["team"] == team)
                & (frame["belief"] == "partial")
                & (frame["order"] == order)
                & (frame["teammate"] == mate)
                & (frame["metric"] == metric)
            ]
            return float(chosen["value"].iloc[0])

        think, act = value(means, "robot", "thinking"), value(means, "robot", "acting")
        total = value(means, "", "total_time")
        even = 1.0 if value(sds, "robot", "tasks") == 0 else float("nan")
        rows.append(
            f"| dissertation | {teams.get(team).short} partial | {order} | "
            f"{think:.2f} ± {value(sds, 'robot', 'thinking'):.2f} | "
            f"{total:.2f} ± {value(sds, '', 'total_time'):.2f} | {total - think - act:.2f} | "
            f"{even:.3f} | 20 of 20 |"
        )
    return rows


def _resets_section(results: pd.DataFrame) -> list[str]:
    """Mean resets per episode of each ATE team (the robot re-initialised its model)."""
    ate = results[results["team"].isin([t.name for t in teams.teams(lambda t: t.ate)])]
    if ate.empty:
        return ["No ATE-POMDP team in this run."]
    episodes = ate.drop_duplicates(["layout", "order", "team", "belief", "episode"])
    means = episodes.groupby(["layout", "order", "team", "belief"], sort=False)["resets"].mean()
    lines = [
        "A reset: the person was not where the robot's model assumed (an impossible "
        "observation), so the robot loaded the model of the person's true perspective "
        "(the dissertation's rule). The full-model teams have no perspective oracle: their "
        "reset is an "
        "observation no modelled behaviour explains, after which they widen their belief "
        "to every perspective. Each of their thinking phases starts from where the person "
        "can be by the robot's own clock and the warnings it caused, so that happens only "
        "when the person leaves the modelled behaviours. Mean resets per episode:",
        "",
        "| layout | order | team | belief | resets |",
        "|---|---|---|---|---:|",
    ]
    for (layout, order, team, belief), value in means.items():
        lines.append(f"| {layout} | {order} | {team} | {belief} | {value:.2f} |")
    return lines


def _full_models_section(results: pd.DataFrame, solver: pd.DataFrame) -> list[str]:
    """The full-model teams next to their per-perspective twins, then the models' sizes."""
    full = results[results["team"].isin(list(PER_PERSPECTIVE))]
    if full.empty:
        return ["No full-model team in this run."]
    means = episode_means(results)
    lines = [
        "ATE-POMDP full (D) and (S) think with one model holding the trajectories of every "
        "perspective, so they never ask where the person is (no perspective oracle); the "
        "per-perspective teams load the model of the person's perspective, told by the "
        "simulation after every completed task. Same episodes (start cells and orders) for "
        "both. Means per episode at c = 1; Δ = full − per-perspective.",
        "",
        "| layout | order | belief | team | total time | collisions | resets "
        "| Δ total | Δ collisions | Δ resets |",
        "|---|---|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for layout, order, team, belief in dict.fromkeys(
        zip(full["layout"], full["order"], full["team"], full["belief"], strict=True)
    ):
        twin = (layout, order, PER_PERSPECTIVE[team], belief)
        for key in (twin, (layout, order, team, belief)):
            if key not in means.index:
                continue
            row = means.loc[key]
            cells = [f"{row[m]:.2f}" for m in ("total_time", "collisions", "resets")]
            deltas = ["", "", ""]
            if key[2] == team and twin in means.index:
                deltas = [f"{row[m] - means.loc[twin][m]:+.2f}" for m in means.columns]
            name = teams.get(str(key[2])).label
            lines.append(
                f"| {layout} | {order} | {belief} | {name} | {' | '.join(cells)} "
                f"| {' | '.join(deltas)} |"
            )
    lines += ["", *_model_sizes(solver)]
    return lines


def _model_sizes(solver: pd.DataFrame) -> list[str]:
    """Per layout and variant: the per-perspective models against the full ones."""
    if solver.empty or "observations" not in solver.columns:
        return ["No solver table with model sizes in this run."]
    lines = [
        "Model sizes and solve times (from `solver.csv`): per layout and variant, the "
        "per-perspective models (D: one per perspective; S: one per perspective and "
        "remaining-task set) against the full models (D: one; S: one per remaining-task "
        "set). States and observations of the largest model; seconds summed over the "
        "models (the grid solve plus any exact attempt). Exact incprune is tried on the "
        f"full models of at most {FULL_EXACT_MAX_STATES} states (the one-task S models) "
        "with the budget of the other models, at most "
        f"{FULL_EXACT_BUDGET_SECONDS:g} s, for its forecast; "
        "larger full models are solved by the grid directly, since on them the exact "
        "sets grow a hundredfold an epoch "
        "(`scripts/bench_full_models.py` measures their exact solves). The last column "
        "counts the full models exact incprune finished on, and the largest one's outcome.",
        "",
        "| layout | variant | models | states (largest) | observations | seconds (sum) "
        "| full models | full states (largest) | full observations | full seconds (sum) "
        "| exact on the full models |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    is_full = solver["perspective"] == "full"
    for (layout, variant), part in solver.groupby(["layout", "variant"], sort=False):
        per, full = part[~is_full.loc[part.index]], part[is_full.loc[part.index]]
        if full.empty:
            continue
        largest = full.loc[full["states"].idxmax()]
        exact = full["method"].eq("incprune").sum()
        outcome = str(largest["reason"]) if isinstance(largest.get("reason"), str) else ""
        if largest["method"] == "incprune":
            outcome = f"finished ({outcome})" if outcome else "finished"
        lines.append(
            f"| {layout} | {variant} | {len(per)} | {_int(per['states'].max())} "
            f"| {_int(per['observations'].max())} | {per['seconds'].sum():.1f} | {len(full)} "
            f"| {_int(largest['states'])} | {_int(largest['observations'])} "
            f"| {full['seconds'].sum():.1f} | {exact}/{len(full)}; largest: {outcome} |"
        )
    return lines


def _int(value: Any) -> str:
    """A count cell ('' when missing)."""
    return "" if pd.isna(value) else str(int(value))


def _appendix_b_section(result: AppendixB | None) -> list[str]:
    """The 8-intention table of the Two-Starts layout and why 6/8 against 8/8."""
    if result is None:
        return ["Not measured in this run."]
    lines = [
        "The Two-Starts layout (two start cells H1, H2): for each of the 8 (start, task) "
        "intentions the person walks its learned trajectory and the robot follows its "
        "solved D policy from b_partial(0). A single start-agnostic model (the "
        "trajectories of both starts, one action per task) against one model per start "
        "(the model of the true start), and the single model with location observations.",
        "",
        *result.markdown(),
        "",
        result.explanation(),
    ]
    return lines


def _location_section(study: pd.DataFrame | None, note: str) -> list[str]:
    """The location-observation study's frame as a table, per layout."""
    if study is None or study.empty:
        return [note or "The location-observation study did not run."]
    lines = [
        "Each observation is the pair (move, cell the person then stands in) instead of "
        "the move alone, |Z| ≤ |A|·|cells|. Per layout, what it does to the models' size "
        "and solve time and to the robots' thinking time and correctness (the study of "
        "`atepomdp.simulation`, run here as is).",
        "",
        "| " + " | ".join(str(c) for c in study.columns) + " |",
        "|" + "---|" * len(study.columns),
    ]
    for row in study.itertuples(index=False):
        cells = [("on" if v else "off") if isinstance(v, bool | np.bool_) else _fmt(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    if note:
        lines += ["", note]
    return lines


def relative(path: Path, root: Path) -> str:
    """A path as report.md links it (relative, forward slashes)."""
    return Path(path).relative_to(root).as_posix()
