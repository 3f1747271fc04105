"""Pictures: the dot source's nodes and edges against the controller, pies that sum to 1,
the layout without Graphviz, and files written whole with a normal mode."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

from atepomdp.errors import RenderError
from atepomdp.pomdp import pictures
from atepomdp.pomdp.belief_space import estimate_belief_for_nodes
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.pictures import (
    MAX_NAMED_STATES,
    graph_shape,
    layout_policy_graph,
    pie_fractions,
    plot_belief_space,
    plot_policy_graph,
    plot_value_function,
    policy_graph_dot,
    save_figure,
)
from atepomdp.pomdp.policy import IMPOSSIBLE, AlphaVectorPolicy
from atepomdp.pomdp.spec import from_spec
from atepomdp.solver.pomdpsolve import PomdpSolve

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def model():
    return tiger()


@pytest.fixture(scope="module")
def solution(model, solver_binary):
    return PomdpSolve(binary=solver_binary).solve(model)


@pytest.fixture(scope="module")
def node_beliefs(model, solution):
    """Beliefs for the pies, from few episodes (pictures need no precision)."""
    return estimate_belief_for_nodes(model, solution.graph, episodes=10, horizon=20)


def _reachable(graph, start) -> tuple[set[int], set[tuple[int, int]]]:
    """Nodes and (tail, head) pairs reachable from start, by a search of the .pg rows."""
    row = {int(n): i for i, n in enumerate(graph.nodes)}
    nodes, pairs, todo = {int(start)}, set(), [int(start)]
    while todo:
        node = todo.pop()
        for nxt in graph.successors[row[node]]:
            if int(nxt) == IMPOSSIBLE:
                continue
            pairs.add((node, int(nxt)))
            if int(nxt) not in nodes:
                nodes.add(int(nxt))
                todo.append(int(nxt))
    return nodes, pairs


def test_dot_source_has_a_node_per_reachable_node_and_an_edge_per_successor(model, solution):
    graph = solution.graph
    source = policy_graph_dot(model, graph)
    nodes, pairs = _reachable(graph, graph.start_node(model.start))
    declared = re.findall(r"^\s+(n\d+) \[label=\"([^\"]*)\"\];$", source, re.MULTILINE)
    edges = re.findall(r"^\s+(n\d+) -> (n\d+) \[label=", source, re.MULTILINE)
    assert len(declared) == len(nodes)
    assert len(edges) == len(pairs)
    assert re.search(r"^\s+start -> n\d+;$", source, re.MULTILINE)
    for _, label in declared:
        assert label.split("\\n")[0] in model.actions
    every = policy_graph_dot(model, graph, reachable_only=False)
    assert len(re.findall(r"\[label=\"[^\"]*\\n", every)) == len(graph.nodes)


def test_pies_are_fractions_that_sum_to_one():
    belief = np.arange(1, 15, dtype=float)
    belief /= belief.sum()
    named = list(range(MAX_NAMED_STATES))
    slices = pie_fractions(belief, named)
    assert sum(f for _, f in slices) == pytest.approx(1.0)
    assert slices[-1][0] is None  # the states not named, pooled
    assert pie_fractions(np.full(3, np.nan), [0, 1, 2]) == []
    single = pie_fractions(np.array([0.0, 1.0, 0.0]), [0, 1, 2])
    assert single == [(1, 1.0)]


def test_without_graphviz_the_own_layout_is_used(model, solution, node_beliefs, monkeypatch):
    monkeypatch.setattr(pictures, "find_dot", lambda: None)
    graph = solution.graph
    shape = graph_shape(graph, graph.start_node(model.start))
    drawn = layout_policy_graph(model, shape, "auto")
    assert drawn.engine == "matplotlib"
    assert set(drawn.centres) == set(shape.nodes)
    assert len(drawn.curves) == len(shape.edges)
    with pytest.raises(RenderError, match="dot is not installed"):
        layout_policy_graph(model, shape, "dot")
    fig = plot_policy_graph(model, graph, beliefs=node_beliefs)
    assert "matplotlib layout" in fig._suptitle.get_text()


def test_graphviz_layout_places_every_node(model, solution):
    if pictures.find_dot() is None:
        pytest.skip("Graphviz's dot is not installed")
    graph = solution.graph
    shape = graph_shape(graph, graph.start_node(model.start))
    drawn = layout_policy_graph(model, shape, "dot")
    assert drawn.engine == "dot"
    assert set(drawn.centres) == set(shape.nodes)
    assert len(drawn.curves) == len(shape.edges)


def test_pictures_are_written_whole_with_a_normal_mode(model, solution, node_beliefs, tmp_path):
    target = tmp_path / "graph.png"
    old = os.umask(0o022)
    try:
        fig = plot_policy_graph(model, solution.graph, beliefs=node_beliefs, layout="matplotlib")
        save_figure(fig, target)
    finally:
        os.umask(old)
    data = target.read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 10_000
    assert target.stat().st_mode & 0o777 == 0o644
    assert [p.name for p in tmp_path.iterdir()] == ["graph.png"]  # no temporary left
    again = tmp_path / "again.png"
    save_figure(fig, again)
    assert again.read_bytes() == data
    svg = tmp_path / "graph.svg"
    save_figure(plot_value_function(model, solution.policy), svg)
    assert "<svg" in svg.read_text()


def test_bad_picture_targets_are_refused(model, solution, tmp_path):
    fig = plot_value_function(model, solution.policy)
    with pytest.raises(RenderError, match=r"\.png"):
        save_figure(fig, tmp_path / "value.gif")
    with pytest.raises(RenderError, match="does not exist"):
        save_figure(fig, tmp_path / "missing" / "value.png")


def _five_states():
    """Five states; a policy with a vector per state (best: the most likely state)."""
    m = from_spec(
        states=5,
        actions=5,
        observations=1,
        T={"*": "identity"},
        O={"*": "uniform"},
        R=np.eye(5),
        discount=0.5,
        start=[0.4, 0.3, 0.2, 0.1, 0.0],
    )
    return m, AlphaVectorPolicy(np.eye(5), range(5), m.actions)


def test_value_function_layouts_by_number_of_states(model, solution, tmp_path):
    two = plot_value_function(model, solution.policy)
    assert len(two.axes) == 1
    assert len(two.axes[0].lines) >= len(solution.policy)  # a line per vector, and V(b)
    m, policy = _five_states()
    pairs = plot_value_function(m, policy)
    assert sum(ax.get_visible() for ax in pairs.axes) == 6  # 4 states with start mass: 6 pairs
    simplex = plot_value_function(m, policy, states=["s0", "s1", "s2"])
    assert len(simplex.axes[0].images) == 1
    with pytest.raises(RenderError, match="no state named"):
        plot_value_function(m, policy, states=["s0", "nowhere"])
    save_figure(simplex, tmp_path / "simplex.png")
    assert (tmp_path / "simplex.png").stat().st_size > 10_000


def test_belief_space_plots_points_and_trajectories(model, solution):
    beliefs = np.array([[0.5, 0.5], [0.85, 0.15], [0.15, 0.85]])
    path = np.array([[0.5, 0.5], [0.85, 0.15]])
    fig = plot_belief_space(model, beliefs, policy=solution.policy, trajectories=[path])
    ax = fig.axes[0]
    assert len(ax.collections[0].get_offsets()) == 3
    m, policy = _five_states()
    grid = plot_belief_space(m, np.full((4, 5), 0.2), policy=policy)
    assert sum(ax.get_visible() for ax in grid.axes) == 6
    with pytest.raises(RenderError, match="values"):
        plot_belief_space(model, np.full((2, 3), 1 / 3))
