"""The pieces of the wall-following experiment (thesis 4.3.1), and its quick run."""

import json
import math

import numpy as np
import pytest
import shapely
from typer.testing import CliRunner

from dav.cli import app
from dav.experiments import wall_following as wf
from dav.world import load_world


def test_nmse_against_hand_computed_values():
    true = np.array([[1.0, 0.0], [0.0, math.pi / 2]])
    pred = np.array([[0.5, 0.0], [0.0, 0.0]])
    # Range-scaled errors: (0.5, 0) and (0, 0.5): squared norms 0.25 each.
    got = wf.nmse(true, pred)
    assert got["nmse"] == pytest.approx(0.25)
    # Range-scaled true outputs (1, 0) and (0, 0.5): mean 0.5, 0.25; spread 0.25 + 0.0625.
    assert got["nmse_variance"] == pytest.approx(0.25 / 0.3125)
    assert wf.nmse(true, true)["nmse"] == 0.0


def test_samples_fall_into_the_bin_of_their_corner():
    world = load_world("msu-floor2")
    corners = {k: np.asarray(v) for k, v in world.goals.items() if k.startswith("corner")}
    teacher = wf.QuotaTeacher(None, corners, wf.QUOTAS)
    assert teacher.bin_of((55.0, 5.0 + wf.CORNER_RADIUS - 0.01, 0.0)) == "corner1"
    assert teacher.bin_of((55.0, 5.0 + wf.CORNER_RADIUS + 0.01, 0.0)) == "straight"
    assert teacher.bin_of((12.0, 20.0, 0.0)) == "corner4"


def test_passers_by_walk_the_loop_the_other_way():
    world = load_world("msu-floor3")
    loop = shapely.LinearRing(world.meta["loop"])
    people = wf.passers_by(world.meta["loop"], 4, np.random.default_rng(0))
    assert len(people) == 4
    starts = [p.path[0] for p in people]
    assert len({tuple(np.round(s, 3)) for s in starts}) == 4  # spread out along the loop
    for p in people:
        assert np.allclose(p.path[0], p.path[-1])
        d = [loop.distance(shapely.Point(q)) for q in p.path]  # mitred outer corners: 0.6 sqrt 2
        assert min(d) == pytest.approx(0.6) and max(d) <= 0.6 * math.sqrt(2) + 1e-9
        assert 0.5 <= p.speed <= 0.9
    # The loop runs counter-clockwise; the people's paths clockwise.
    assert shapely.LinearRing(world.meta["loop"]).is_ccw
    assert not shapely.LinearRing(people[0].path).is_ccw


def test_wall_following_quick(tmp_path):
    result = CliRunner().invoke(
        app, ["experiment", "wall-following", "--quick", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    doc = json.loads((tmp_path / "results.json").read_text())
    m, thesis = doc["metrics"], doc["thesis"]
    bins = [m[f"samples_{b}"] for b in wf.QUOTAS]
    assert sum(bins) == m["samples"] > 0
    for k in range(1, 6):  # every corner was demonstrated up to its (scaled) quota
        assert m[f"samples_corner{k}"] >= round(0.1 * wf.QUOTAS[f"corner{k}"])
    assert m["floor3_samples"] == 500
    for prefix in ("loo", "floor3"):
        assert 0 < m[f"{prefix}_nmse"] < m[f"{prefix}_nmse_variance"]  # the spread is < 1
        assert m[f"{prefix}_mean_error"] > 0
    assert m["long_run_hours"] == pytest.approx(300 / 3600, rel=1e-3)
    assert thesis["loo_nmse"] == 0.117 and thesis["floor3_nmse"] == 0.086
    assert (tmp_path / "brain-floor2").exists()
    assert (tmp_path / "error-histograms.png").exists() and (tmp_path / "trajectories.png").exists()
