"""The shortest-path search: hand-computed cases, replay through the world, and brute force."""

import json

import pytest
import torch

from dockbot.world.docking import Outcome, WorldConfig, classify, move
from dockbot.world.shortest import (
    SEARCH_THREADS,
    heuristic_table,
    lower_bound,
    main,
    shortest_lengths,
    shortest_path,
    shortest_paths,
)

CFG = WorldConfig()


@pytest.fixture(autouse=True)
def search_threads():
    """The search's thread count, as its programs set it (conftest gives the others theirs back after)."""
    torch.set_num_threads(SEARCH_THREADS)


# A coarse table builds in about a second; the search is exact whatever the cell.
CELL = 0.3


def replay_outcomes(cfg, x, y, phi, actions):
    """Outcomes after each action, stepping one robot in float32 exactly as DockingWorld does."""
    x, y, phi = (torch.tensor([v], dtype=torch.float32) for v in (x, y, phi))
    outcomes = []
    for action in actions:
        x, y, phi = move(cfg, x, y, phi, torch.tensor([action]))
        outcomes.append(int(classify(cfg, x, y, phi)[0]))
    return outcomes


def assert_docks(cfg, start, path):
    outcomes = replay_outcomes(cfg, *start, path)
    assert outcomes[-1] == Outcome.DOCKED
    assert all(o == Outcome.RUNNING for o in outcomes[:-1])


def brute_force_length(cfg, start, max_len):
    """The least k <= max_len for which some of the 4^k sequences docks, else None (no dedupe, no bound).

    Prefixes that already ended are dropped: no sequence extending them can be valid.
    """
    x, y, phi = (torch.tensor([v], dtype=torch.float32) for v in start)
    for length in range(1, max_len + 1):
        n = x.numel()
        action = torch.arange(4).repeat(n)
        x, y, phi = move(cfg, x.repeat_interleave(4), y.repeat_interleave(4), phi.repeat_interleave(4), action)
        outcome = classify(cfg, x, y, phi)
        if (outcome == Outcome.DOCKED).any():
            return length
        running = outcome == Outcome.RUNNING
        x, y, phi = x[running], y[running], phi[running]
    return None


def test_one_forward_step_docks():
    # x = 2.0 - 0.9 = 1.1 < 1.5, lat = 0, phi = 0: docked after one forward move.
    assert shortest_path(CFG, 2.0, 0.0, 0.0, cell=None) == [0]
    assert shortest_path(CFG, 2.0, 0.0, 0.0, cell=CELL) == [0]


def test_docking_box_edge_is_strict():
    # fwd must be < 1.5: from x = 2.4 one move leaves x = 1.5 (not docked), so it takes two.
    path = shortest_path(CFG, 2.4, 0.0, 0.0, cell=None)
    assert path is not None and len(path) == 2
    assert_docks(CFG, (2.4, 0.0, 0.0), path)


def test_straight_approach_counts_moves():
    # From x = 10 on the centre line: 10 - 0.9 n < 1.5 first holds at n = 10.
    assert shortest_path(CFG, 10.0, 0.0, 0.0, cell=CELL) == [0] * 10


def test_lateral_shift_needs_turns_and_backing_up():
    # |y| = 1.5: at least 0.5 px sideways, so turns out and back. Turning twice and driving three
    # times (0.9 sin 0.2 = 0.179 px each) would do, but from x = 2 the second move hits the table
    # (x < 4 sin 0.2); backing up twice first makes it 9 steps.
    start = (2.0, 1.5, 0.0)
    path = shortest_path(CFG, *start, cell=CELL)
    assert path is not None and len(path) == 9
    assert_docks(CFG, start, path)
    assert brute_force_length(CFG, start, 9) == 9
    assert shortest_path(CFG, *start, cell=None) is not None


@pytest.mark.parametrize(
    "start", [(2.0, 0.0, 0.0), (3.0, 0.5, 0.0), (4.5, -0.9, 0.0), (2.2, 1.2, 0.0), (5.0, 0.0, 0.1), (1.0, 0.0, 0.2)]
)
def test_no_shorter_sequence_than_brute_force(start):
    expected = brute_force_length(CFG, start, 6)
    for cell in (None, CELL):
        path = shortest_path(CFG, *start, cell=cell)
        if expected is None:
            assert path is None or len(path) > 6
        else:
            assert path is not None and len(path) == expected
            assert_docks(CFG, start, path)


def test_batch_paths_replay_and_match_geometric_bound_search():
    starts = torch.tensor([[6.0, 3.0, 0.0], [3.0, -4.0, 0.0], [12.0, 0.3, 0.0], [1.0, 2.5, 0.0]])
    paths = shortest_paths(CFG, starts, cell=CELL)
    for start, path in zip(starts.tolist(), paths, strict=True):
        assert path is not None
        assert_docks(CFG, start, path)
    lengths = shortest_lengths(CFG, starts, cell=None)
    assert lengths.dtype == torch.int64
    assert lengths.tolist() == [len(p) for p in paths]


def test_mirror_start_has_same_length():
    # The world is symmetric under y -> -y, phi -> -phi (left <-> right).
    starts = torch.tensor([[5.0, 3.3, 0.0], [5.0, -3.3, 0.0]])
    first, second = shortest_lengths(CFG, starts, cell=CELL).tolist()
    assert first == second > 0


def test_not_found_within_limits_is_minus_one():
    starts = torch.tensor([[10.0, 0.0, 0.0], [6.0, 3.0, 0.0]])
    assert shortest_lengths(CFG, starts, max_steps=5, cell=CELL).tolist() == [-1, -1]
    assert shortest_path(CFG, 10.0, 0.0, 0.0, max_steps=9, cell=CELL) is None
    assert shortest_lengths(CFG, starts[1:], max_frontier=1, cell=None).tolist() == [-1]


def test_bounds_never_exceed_true_lengths():
    starts = torch.tensor([[6.0, 3.0, 0.0], [3.0, -4.0, 0.0], [2.0, 1.5, 0.0], [9.0, -4.0, 0.0]])
    true = shortest_lengths(CFG, starts, cell=CELL)
    zero = torch.zeros(4, dtype=torch.int64)
    assert (lower_bound(CFG, starts[:, 0], starts[:, 1], zero) <= true).all()
    assert (heuristic_table(CFG, CELL).lookup(starts[:, 0], starts[:, 1], zero) <= true).all()
    # Along a shortest path, the table bound never exceeds the steps still to go.
    path = shortest_path(CFG, 3.0, -4.0, 0.0, cell=CELL)
    x, y, phi = (torch.tensor([v]) for v in (3.0, -4.0, 0.0))
    k = torch.zeros(1, dtype=torch.int64)
    for done, action in enumerate(path[:-1], start=1):
        x, y, phi = move(CFG, x, y, phi, torch.tensor([action]))
        k += int(action == 2) - int(action == 3)
        assert int(heuristic_table(CFG, CELL).lookup(x, y, k)) <= len(path) - done


def test_cli_prints_summary(capsys):
    # A short max-steps keeps it quick: far starts come back as not found, never as a guess.
    assert main(["--episodes", "20", "--seed", "1", "--cell", str(CELL), "--max-steps", "20"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["starts"] == 20 and summary["found"] + summary["not_found"] == 20
    assert summary["not_found"] > 0 and summary["max"] <= 20
    assert summary["replay_failures"] == 0


def test_cli_reads_starts_csv(tmp_path, capsys):
    path = tmp_path / "starts.csv"
    path.write_text("x,y,phi\n2.0,0.0,0.0\n10.0,0.0,0.0\n")
    assert main(["--starts", str(path), "--cell", str(CELL)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["mean"] == 5.5 and summary["max"] == 10 and summary["min"] == 1
