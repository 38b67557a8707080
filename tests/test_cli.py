"""The ``dav`` command line, run as a user would."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from dav.cli import app

runner = CliRunner()


def test_experiment_ihdr_cross_quick_writes_results_and_plots(tmp_path):
    result = runner.invoke(app, ["experiment", "ihdr-cross", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["experiment"] == "ihdr-cross" and doc["quick"] is True and doc["seed"] == 0
    assert set(doc["thesis"]) <= set(doc["metrics"])
    m = doc["metrics"]
    assert m["n_train"] == 20000
    assert m["nmse_2d"] < 0.03 and m["nmse_100d"] < 0.03
    assert m["nmse_200d_lwr_leaves"] < m["nmse_200d_nn_leaves"]
    for png in ("learning_curves.png", "surfaces_200d.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "nmse_200d" in result.output


def test_unknown_experiment_lists_the_known_ones():
    result = runner.invoke(app, ["experiment", "nonesuch"])
    assert result.exit_code != 0
    assert "ihdr-cross" in result.output


def test_experiment_list():
    result = runner.invoke(app, ["experiment", "list"])
    assert result.exit_code == 0 and "ihdr-cross" in result.output.split()


def test_world_show_draws_a_png(tmp_path):
    out = tmp_path / "w.png"
    result = runner.invoke(app, ["world", "show", "msu-floor2", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_world_show_names_a_bad_world():
    result = runner.invoke(app, ["world", "show", "atlantis"])
    assert result.exit_code != 0 and "msu-floor2" in result.output


def test_world_list():
    result = runner.invoke(app, ["world", "list"])
    assert "unknown-obstacles" in result.output.split()


def test_experiment_planner_costs_quick(tmp_path):
    result = runner.invoke(app, ["experiment", "planner-costs", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    m = json.loads((tmp_path / "results.json").read_text())["metrics"]
    assert m["c_turning"] < m["b_turning"]  # the turning term straightens the path
    assert m["d_clearance"] > m["c_clearance"]  # the repulsive term keeps it off obstacles
    assert m["b_length"] < m["a_length"]  # the length term shortens it
    assert m["f_reached"] == 1.0 and m["f_collisions"] == 0 and m["f_replans"] >= 1
    for png in ("costs_a_to_c.png", "costs_d_to_f.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"


def test_experiment_attention_quick(tmp_path):
    result = runner.invoke(
        app, ["experiment", "attention", "--quick", "--out", str(tmp_path), "--workers", "1"]
    )
    assert result.exit_code == 0, result.output
    doc = json.loads((tmp_path / "results.json").read_text())
    m = doc["metrics"]
    assert m["samples"] > 500 and m["runs"] == 10
    # The three trees predict held-out actions better than the constant mean action does.
    for tree in ("attention", "clipped", "raw"):
        assert m[f"loo_error_omega_{tree}"] < m["loo_error_omega_constant"]
        assert m[f"loo_error_v_{tree}"] < m["loo_error_v_constant"]
    # Table 5.3 in small: in the unseen corridor each tree drives on, lasting most runs at 0.3
    # m/s or more (18 m a minute: a learner that did not learn stands still, one that learned
    # noise collides). At this size (600 corrections, 10 runs of a minute) the trees are not
    # told apart (attention 0.8, raw 0.9); the full run's 0.91 against 0.41 takes 2,000
    # corrections and 100 runs (docs/experiments/attention.md). Eq. 5.5 itself is tested in
    # tests/nav/test_attention.py.
    for tree in ("attention", "clipped", "raw"):
        assert m[f"success_{tree}"] >= 0.7 and m[f"distance_{tree}"] > 18.0, tree
    # The teacher itself, from the same starts, never collides and keeps moving (one that
    # reverses its turns on the spot as the view changes dithers: 1 success in these 10).
    assert m["lasted_teacher"] == 1.0 and m["success_teacher"] >= 0.9
    assert m["long_run_collisions_attention"] == 0
    from dav.experiments.attention import WIDEN
    from dav.nav.navigator import Brain
    from dav.nav.presets import THRESHOLD

    brains = {n: Brain.load(tmp_path / f"brain-{n}.dav") for n in ("attention", "clipped", "raw")}
    assert all(b.samples == m["samples"] for b in brains.values())
    assert brains["attention"].attention == THRESHOLD and brains["attention"].reach is None
    assert brains["clipped"].attention is None and brains["clipped"].reach == THRESHOLD
    assert brains["raw"].attention is None and brains["raw"].reach is None
    assert all(b.widen == WIDEN for b in brains.values())


def test_experiment_navigate_quick(tmp_path):
    result = runner.invoke(app, ["experiment", "navigate", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    m = json.loads((tmp_path / "results.json").read_text())["metrics"]
    # The planner with either baseline controller reaches all four goals without a collision.
    for name in ("dwa", "oracle"):
        assert m[f"{name}_goals_reached"] == 4
        assert all(m[f"{name}_G{i}_collisions"] == 0 for i in range(1, 5))
    # So does the learned navigator, taught only on scenarios-16 (600 samples; an untaught
    # brain never moves): Fig. 5.11. The full run's figures are in the README.
    assert m["learned_goals_reached"] == 4
    assert all(m[f"learned_G{i}_collisions"] == 0 for i in range(1, 5))
    assert (tmp_path / "brain-navigate.dav").exists()


def test_experiment_corner_quick(tmp_path):
    result = runner.invoke(app, ["experiment", "corner", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    m = json.loads((tmp_path / "results.json").read_text())["metrics"]
    # Fig. 5.12: the learned navigator, on the Kalman filter's pose, reaches the goal unharmed.
    assert m["learned_success"] == 1.0 and m["learned_collisions"] == 0
    assert m["oracle_success"] == 1.0
    assert 0 < m["learned_pose_error"] < 1.0


def test_experiment_crowd_quick(tmp_path):
    result = runner.invoke(app, ["experiment", "crowd", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    m = json.loads((tmp_path / "results.json").read_text())["metrics"]
    for name in ("learned", "dwa", "oracle"):
        # A pass runs the corridor's length (26 m between the ends, within 2 m of each).
        assert m[f"{name}_path_length"] >= 26.0 * m[f"{name}_passes"]
    # The teacher of walking people walks the crowd unharmed, end to end and back, and never
    # waits long for anyone (the plain oracle stood for minutes beside a person who waited for
    # it); the brain it taught in the other corridor does the same here (an untaught brain
    # never moves, one that learned to stop by people stops for good, one that turns into a
    # lane meets someone).
    assert m["taught_samples"] == 2000
    for name in ("oracle", "learned", "cautious", "guarded"):
        assert m[f"{name}_collisions"] == 0 and m[f"{name}_passes"] >= 2
        assert m[f"{name}_longest_stop"] < 5.0
    assert (tmp_path / "brain-crowd.dav").exists()


class Halting:
    """A teacher that stands every other cycle and else creeps on at 0.2 m/s."""

    def __init__(self):
        self.cycles = 0

    def intervene(self, robot_action, ranges, bearings, max_range, heading, velocity):
        self.cycles += 1
        return np.array([0.0 if self.cycles % 2 else 0.2, 0.0])


def test_the_crowds_teacher_stands_are_not_taught():
    from dav.experiments.crowd import teach_in_crowd
    from dav.nav import presets

    def taught(**kw):  # the actions of the (unsettled) brain's samples
        brain = teach_in_crowd(presets.new_brain(presets.THRESHOLD), 30, 0, teacher=Halting, **kw)
        assert brain.samples == 30
        return {tuple(sample[-1]) for sample in brain.early}

    assert taught() == {(0.2, 0.0)}  # the experiment's: held
    assert taught(learns_stands=True) == {(0.0, 0.0), (0.2, 0.0)}


def test_a_collision_with_a_person_behind_the_scan_line_is_told_apart():
    from dav.experiments.crowd import Watch
    from dav.world import load_world
    from dav.world.sim import Simulator

    world = load_world("crowd")  # its first walker starts at (28, 2.3), radius 0.25 m
    sim = Simulator(world, seed=0)
    watch = Watch(sim)
    assert watch._behind(np.array([28.65, 2.3, 0.0]))  # 5 cm behind Dav's 0.35 m half length
    assert not watch._behind(np.array([28.65, 2.3, math.pi]))  # facing the person
    assert not watch._behind(np.array([29.0, 2.3, 0.0]))  # 0.4 m off: nothing touched


def test_the_corridor_route_turns_back_short_of_each_end_wall():
    from dav.experiments.crowd import corridor_route
    from dav.world import load_world

    route = corridor_route(load_world("crowd"))
    assert route.length == pytest.approx(2 * (30.0 - 1.2) + 2 * 0.1)
    assert route.heading((15.0, 1.45, 0.0)) == pytest.approx(0.0, abs=1e-9)  # out along y 1.45
    assert route.points[:, 0].min() == 0.6 and route.points[:, 0].max() == 29.4


def test_the_corridors_return_side_does_not_steal_the_progress_before_the_turn():
    from dav.experiments.crowd import corridor_route
    from dav.world import load_world

    # Out along the corridor, drifted onto the return side's line (y 1.55, 0.1 m off its own):
    # the route heads out from 0.45 m past its turn at x 0.6 to 0.45 m short of its turn at
    # 29.4. With a window of 3 m the return side, 2 (29.4 - x) + 0.1 m of arc ahead (or as much
    # behind near x 0.6), took the progress within 1.45 m of either turn, and the teacher turned
    # back among the people waiting at their path's end.
    route = corridor_route(load_world("crowd"))
    route.advance((1.5, 1.45, 0.0))  # found on the side it drives out on
    for x in np.arange(1.5, 28.95, 0.05):
        pose = (x, 1.55, 0.0)
        route.advance(pose)
        assert abs(route.heading(pose)) < math.pi / 2, x
    assert route.progress == pytest.approx(28.95 - 0.6, abs=0.06)


def test_a_pass_runs_from_one_end_of_the_corridor_to_the_other():
    from dav.experiments.crowd import passes

    x = np.array([1.0, 5.0, 29.0, 28.5, 15.0, 29.5, 1.5, 0.5, 12.0])
    assert passes(x, 30.0) == 2  # out (1 -> 29), a turn short of the start, back (29.5 -> 1.5)
    assert passes(np.array([5.0, 20.0, 10.0]), 30.0) == 0


def test_experiment_barn_quick(tmp_path):
    result = runner.invoke(app, ["experiment", "barn", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    m = json.loads((tmp_path / "results.json").read_text())["metrics"]
    assert m["worlds"] == 5 and m["runs_per_world"] == 1
    # The learned navigator reaches at least one of the five goals (an untaught brain, or a
    # planner that led it into the obstacles, reaches none), no faster than the Jackal's
    # 2 m/s allows over the 10 m, and scores what its successes earn.
    assert m["learned_success"] >= 0.2
    assert 10.0 / 2.0 <= m["learned_time"] < 100.0
    assert m["learned_score"] > 0
    # The scripted teacher, on a map it builds from its laser, never touches a cylinder; nor
    # does the same brain behind the innate veto, which reaches at least as many goals (here
    # the brain alone, taught on 12 worlds, collides in three of the five).
    assert m["oracle_collision"] == 0 and m["oracle_success"] >= 0.6
    assert m["guarded_collision"] == 0 and m["guarded_success"] >= m["learned_success"]
    # That took vetoes (the brain alone collided), yet the brain's own action drove most cycles.
    assert 0 < m["guarded_vetoed"] < 0.25
    assert m["teaching_wall_seconds"] > 0 and m["guarded_wall_seconds"] > 0
    # Nearly all the teacher imposed was driving: it holds the robot only where it stands
    # boxed in, and it leaves a place nearer than its margin instead of standing there.
    assert m["held_stands"] < 0.1


def test_barn_teaching_counts_the_teachers_stands_held_apart_from_its_lessons(monkeypatch):
    from dav.experiments import barn
    from dav.nav import presets

    monkeypatch.setattr(barn, "BARN_TEACHER", Halting())
    counts = []
    brain = barn.teach_on_worlds(
        presets.goal_brain(), [1], passes=1, seed=0, rehearsals=0, on_visit=counts.append
    )
    (run,) = counts
    # what held_stands is made of: every stand held and not taught, every creep taught
    assert run.held > 0 and abs(run.held - run.imposed) <= 1
    assert brain.samples == run.imposed
    assert {tuple(sample[-1]) for sample in brain.early} == {(0.2, 0.0)}


def test_a_barn_rehearsal_drives_behind_the_veto_and_learns_only_what_it_released():
    from dav.experiments import barn
    from dav.nav import presets

    visits = []
    brain = barn.teach_on_worlds(
        presets.goal_brain(nearness=barn.NEARNESS),
        [1],
        passes=1,
        seed=3,
        rehearsals=1,
        on_visit=visits.append,
    )
    taught, rehearsed = visits
    assert taught.teacher is not None and taught.guard is None and taught.rehearsed == 0
    assert rehearsed.teacher is None and rehearsed.guard is barn.BARN_GUARD
    # the veto acted, and each of its moves (not its stops) became a lesson, nothing else did
    assert 0 < rehearsed.rehearsed <= rehearsed.vetoed and rehearsed.imposed == 0
    assert brain.samples == taught.imposed + rehearsed.rehearsed


def test_a_barn_run_is_scored_by_the_benchmark_s_formula():
    from types import SimpleNamespace

    from dav.experiments.barn import outcome

    world = SimpleNamespace(benchmarks={"barn": {"path_length_m": 10.0}})  # OT = 5 s

    def run(success, collisions, time):
        return SimpleNamespace(success=success, collisions=collisions, time=time)

    # by hand: OT / clip(AT, c OT, 8 OT), for c = 2 (10 s) and c = 4 (20 s); 8 OT = 40 s
    for time, score, score_4ot in ((7.0, 0.5, 0.25), (30.0, 5 / 30, 5 / 30), (50.0, 0.125, 0.125)):
        got = outcome(world, run(True, 0, time))
        assert (got["score"], got["score_4ot"]) == pytest.approx((score, score_4ot))
        assert got["success"] and not got["collision"] and not got["timeout"]
    crashed, late = outcome(world, run(False, 1, 12.0)), outcome(world, run(False, 0, 100.0))
    assert crashed["collision"] and not crashed["timeout"] and crashed["score"] == 0
    assert late["timeout"] and not late["collision"] and late["score_4ot"] == 0


def test_a_taught_brain_is_loaded_once_and_driving_leaves_it_as_it_was(tmp_path):
    from dav.experiments import barn
    from dav.nav import presets

    brain = barn.teach_on_worlds(presets.goal_brain(nearness=barn.NEARNESS), [1], passes=1, seed=3)
    path = tmp_path / "brain.dav"
    brain.save(path)
    loaded = barn.taught_brain(path)
    for driver in ("learned", "cautious", "guarded"):  # each run loads it, as the workers do
        barn.one_run((1, 0, driver, path, 5, None))
        assert barn.taught_brain(path) is loaded
    loaded.save(tmp_path / "after.dav")
    assert (tmp_path / "after.dav").read_bytes() == path.read_bytes()
    brain.learn_one(np.full(len(brain.context.range_mean), 2.0), (0.5, 0.0), 0.0, (0.5, 0.1))
    brain.save(path)  # saved again: loaded again
    assert barn.taught_brain(path) is not loaded
    assert barn.taught_brain(path).samples == loaded.samples + 1


def test_barn_robots_start_with_an_empty_map_and_learn_it_from_the_laser():
    from dav.experiments.barn import laser_planner
    from dav.world import load_world
    from dav.world.robot import RobotSpec
    from dav.world.sim import Simulator

    world = load_world("barn-000")
    planner = laser_planner(world)
    assert not planner.grid.occupied.any()
    # the Jackal's inscribed radius and the teacher's creep margin
    assert planner.inflation == pytest.approx(0.43 / 2 + 0.05)
    sim = Simulator(world, seed=0, robot=RobotSpec.jackal())
    scan, laser = sim.last.scan, sim.laser
    assert planner.observe(sim.pose, scan, laser.bearings, laser.max_range) > 0
    assert planner.grid.occupied.any()


def test_a_teaching_visit_ends_once_the_robot_has_stood_its_time():
    from dav.experiments.barn import JACKAL, standing_for
    from dav.nav.drive import Episode
    from dav.world import load_world
    from dav.world.sim import Simulator

    run = Episode(Simulator(load_world("barn-000"), seed=0, robot=JACKAL), None)
    enough, never = standing_for(run, 0.5), standing_for(run, None)
    # at rest from the start: the fifth look at 10 Hz is 0.5 s of standing
    assert [enough() for _ in range(5)] == [False] * 4 + [True]
    run.cycle((0.5, 0.0))  # a move starts the count afresh
    assert not enough()
    looks = 1
    while not enough():
        run.cycle((0.0, 0.0))
        looks += 1
    assert 5 <= looks < 15  # braking from 0.5 m/s, then 0.5 s standing
    assert not any(never() for _ in range(50))


def test_teach_serves_then_saves_and_replay_rebuilds_the_brain(tmp_path):
    import socket

    from dav.nav.navigator import Brain

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    result = runner.invoke(
        app, ["teach", "--seconds", "4", "--port", str(port), "--folder", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert f"http://127.0.0.1:{port}" in result.output
    saved = Brain.load(tmp_path / "brain.dav")
    assert saved.samples >= 1  # the scripted teacher's first correction at least
    (log,) = tmp_path.glob("session-*.mcap")
    out = tmp_path / "again.dav"
    result = runner.invoke(app, ["replay", str(log), "--brain", str(out)])
    assert result.exit_code == 0, result.output
    again = Brain.load(out)
    assert again.samples == saved.samples
    assert again.tree.to_record()[1] == saved.tree.to_record()[1]
    # Starting again resumes the folder's brain: it grows, it is never replaced.
    args = ["teach", "--seconds", "3", "--port", str(port), "--folder", str(tmp_path)]
    result = runner.invoke(app, [*args, "--token", "tok"])
    assert result.exit_code == 0, result.output
    assert f"resumed ({saved.samples} samples)" in result.output
    assert f"http://127.0.0.1:{port}/?token=tok" in result.output
    assert Brain.load(tmp_path / "brain.dav").samples >= saved.samples
    # --new starts a brain beside it.
    before = (tmp_path / "brain.dav").read_bytes()
    result = runner.invoke(app, [*args, "--new"])
    assert result.exit_code == 0, result.output
    assert "brain-2.dav, new" in result.output
    assert (tmp_path / "brain.dav").read_bytes() == before
    assert Brain.load(tmp_path / "brain-2.dav").samples >= 1


def test_replay_and_teach_name_bad_input(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_text("not a recording")
    result = runner.invoke(app, ["replay", str(junk), "--brain", str(tmp_path / "b.dav")])
    assert result.exit_code != 0 and "not an MCAP recording" in result.output
    assert not (tmp_path / "b.dav").exists()
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = str(busy.getsockname()[1])
        result = runner.invoke(app, ["teach", "--port", port, "--folder", str(tmp_path / "t")])
        assert result.exit_code != 0 and "choose another with --port" in result.output
        assert not (tmp_path / "t").exists()  # nothing started, nothing written
    result = runner.invoke(app, ["teach", "--world", "no-such-world", "--seconds", "1"])
    assert result.exit_code != 0 and "no-such-world" in result.output
    bad = tmp_path / "bad.dav"
    bad.write_bytes(b"garbage")
    result = runner.invoke(app, ["teach", "--brain", str(bad), "--seconds", "1"])
    assert result.exit_code != 0 and "--brain" in result.output


def test_every_cli_error_is_one_line_naming_the_option(tmp_path):
    cases = [
        (["train", "--world", "msu-floor2", "--out", "x.dav", "--minutes", "-1"], "--minutes"),
        (["replay", str(tmp_path / "missing.mcap"), "--brain", "b.dav"], "No such file"),
        (["navigate", "--world", "nowhere", "--brain", "b.dav", "--wander"], "--world"),
        (
            ["navigate", "--world", "msu-floor2", "--brain", str(tmp_path / "b.dav"), "--wander"],
            "--brain",
        ),
        (["experiment", "no-such"], "unknown experiment"),
        (["world", "show"], "Missing"),
    ]
    for args, named in cases:
        result = runner.invoke(app, args)
        lines = [line for line in result.output.splitlines() if line.strip()]
        assert result.exit_code == 2, (args, result.output)
        assert len(lines) == 1 and lines[0].startswith("dav: error: "), (args, result.output)
        assert named in lines[0], (args, lines[0])
        assert "Traceback" not in result.output and "Errno" not in result.output


def test_version_names_the_package_and_the_core_build():
    import subprocess

    from dav import __version__

    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    line = result.output.strip()
    assert line.startswith(f"dav {__version__} (Rust core {__version__} ")
    head = subprocess.run(
        ["git", "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True, check=False
    )
    built_from = line.split()[5]
    # the core names a commit of this repository (the one it was built at, maybe older)
    ok = subprocess.run(["git", "cat-file", "-e", built_from], capture_output=True, check=False)
    assert head.returncode != 0 or ok.returncode == 0, line


def test_experiment_joint_control_quick(tmp_path):
    result = runner.invoke(app, ["experiment", "joint-control", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    m = json.loads((tmp_path / "results.json").read_text())["metrics"]
    assert m["hold_pd_rms_error"] == pytest.approx(m["hold_pd_predicted_error"], rel=0.05)
    assert m["hold_gravity_pd_rms_error"] < 1e-9 < m["hold_pd_rms_error"]
    assert m["move_gravity_pd_damping_rms_error"] < 1e-3 < m["move_pd_rms_error"]
    assert (tmp_path / "joint_errors.png").stat().st_size > 10_000


def test_experiment_base_circle_quick(tmp_path):
    result = runner.invoke(app, ["experiment", "base-circle", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    m = json.loads((tmp_path / "results.json").read_text())["metrics"]
    assert m["nominal_rms_radial_error"] <= 0.02
    assert m["heavy_rms_radial_error"] <= 0.05 and m["heavy_max_radial_error"] <= 0.15
    assert m["heavy_rms_radial_error"] > 5 * m["nominal_rms_radial_error"]  # the mismatch shows
    assert m["noisy_dead_reckoning_drift"] > 0.005  # noise makes the estimate part from truth
    assert m["unsynced_corrected_converged_after"] <= 1.0
    assert (
        m["unsynced_corrected_off_distribution_integral"] < m["unsynced_off_distribution_integral"]
    )
    assert m["unsynced_dead_reckoning_drift"] > 1e-3  # the tyres slip
    for plot in ("base_circle.png", "unsynced.png"):
        assert (tmp_path / plot).stat().st_size > 10_000


def test_dynamics_is_navigates_flag_only(tmp_path):
    result = runner.invoke(app, ["experiment", "corner", "--dynamics", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "only navigate takes --dynamics" in result.output


def test_navigate_drives_the_dynamic_base_with_dynamics(tmp_path):
    brain = tmp_path / "brain.dav"
    taught = runner.invoke(
        app, ["train", "--world", "msu-floor2", "--out", str(brain), "--minutes", "0.5"]
    )
    assert taught.exit_code == 0, taught.output
    runs = {}
    for flags in ([], ["--dynamics"]):
        result = runner.invoke(
            app,
            ["navigate", "--world", "msu-floor2", "--brain", str(brain), "--wander"]
            + ["--minutes", "0.2", "--json", *flags],
        )
        assert result.exit_code == 0, result.output
        runs[bool(flags)] = json.loads(result.output)
    assert runs[False]["path_length"] > 1.0 and runs[True]["path_length"] > 1.0  # both move
    assert runs[True]["path_length"] != runs[False]["path_length"]  # on another plant


def test_navigate_through_a_lockstepped_server_gives_the_in_process_figures(tmp_path):
    from dav.server.system import System, default_config

    brain = tmp_path / "brain.dav"
    taught = runner.invoke(
        app, ["train", "--world", "msu-floor2", "--out", str(brain), "--minutes", "0.3"]
    )
    assert taught.exit_code == 0, taught.output
    args = ["navigate", "--world", "msu-floor2", "--brain", str(brain), "--goal", "corner1"]
    args += ["--minutes", "0.3", "--json", "--seed", "5"]
    local = runner.invoke(app, args)
    cfg = default_config("navigation")
    cfg["server"]["bind"] = "127.0.0.1:0"
    cfg["world"] |= {"lockstep": True, "seed": 5}
    with System(cfg) as system:
        host, port = system.address
        remote = runner.invoke(app, [*args, "--server", f"{host}:{port}"])
    assert local.exit_code == 0 and remote.exit_code == 0, remote.output
    assert json.loads(remote.output) == json.loads(local.output)
    assert json.loads(local.output)["path_length"] > 3.0


def test_serve_lists_its_devices_and_refuses_bad_configurations(tmp_path):
    result = runner.invoke(
        app, ["serve", "--config", "navigation", "--bind", "127.0.0.1:0", "--seconds", "0.3"]
    )
    assert result.exit_code == 0, result.output
    assert "msu-floor2, in real time" in result.output and "ranges[361]" in result.output
    bad = tmp_path / "bad.toml"
    bad.write_text('[[device]]\nname = "x"\ndriver = "sonar"\n')
    cases = [
        (["serve", "--config", str(bad)], "unknown driver 'sonar'"),
        (["serve", "--config", "nowhere.toml"], "No such file"),
        (["serve", "--config", "navigation", "--bind", "0.0.0.0:0"], "requires a shared secret"),
        (
            ["navigate", "--world", "msu-floor2", "--brain", "b", "--wander", "--server", "x"],
            "expected HOST:PORT",
        ),  # fmt: skip
    ]
    for args, named in cases:
        out = runner.invoke(app, args)
        lines = [line for line in out.output.splitlines() if line.strip()]
        assert out.exit_code == 2 and len(lines) == 1 and named in lines[0], (args, out.output)


def test_navigate_takes_a_start_and_goal_in_a_ros_maps_frame(tmp_path):
    from dav.nav import presets
    from dav.nav.drive import drive
    from dav.world import load_world
    from dav.world.sim import Simulator
    from tests.world.test_places import corridor_map

    world = corridor_map(tmp_path)
    brain, taught = tmp_path / "b.dav", presets.avoidance_brain()
    drive(Simulator(load_world("corridor-obstacles")), taught, seconds=10,
          teacher=presets.avoidance_teacher())  # fmt: skip
    taught.save(brain)
    base = ["navigate", "--world", str(world), "--brain", str(brain), "--minutes", "0.05"]
    ok = runner.invoke(app, [*base, "--start", "-0.5,6.1,0", "--goal", "3.8,10.3", "--json"])
    assert ok.exit_code == 0, ok.output
    for args, named in [
        (["--start", "0,8,0", "--goal", "3.8,10.3"], "--start: start: (0, 8) is in an occupied"),
        (["--start", "-0.5,6.1,0", "--goal", "-2,6"], "--goal: goal: (-2, 6) is in an unknown"),
        (["--start", "-0.5,6.1", "--goal", "3.8,10.3"], "--start: expected X,Y,YAW"),
        (["--start", "a,b,c", "--goal", "3.8,10.3"], "expected numbers X,Y[,YAW]"),
    ]:
        out = runner.invoke(app, [*base, *args])
        lines = [line for line in out.output.splitlines() if line.strip()]
        assert out.exit_code == 2 and len(lines) == 1 and named in lines[0], (args, out.output)


def test_teach_teaches_the_robot_of_a_device_server(tmp_path):
    import socket

    from dav.nav.navigator import Brain
    from dav.server.system import System, default_config

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cfg = default_config("navigation")
    cfg["server"]["bind"] = "127.0.0.1:0"
    cfg["world"]["lockstep"] = True
    with System(cfg) as system:
        host, server_port = system.address
        args = ["teach", "--seconds", "4", "--port", str(port), "--folder", str(tmp_path)]
        result = runner.invoke(app, [*args, "--server", f"{host}:{server_port}"])
        ticks = system.robot.ticks
    assert result.exit_code == 0, result.output
    assert Brain.load(tmp_path / "brain.dav").samples >= 1
    assert ticks > 10  # the session stepped the server's world
    bad = runner.invoke(app, [*args, "--server", "127.0.0.1:1", "--folder", str(tmp_path / "b")])
    lines = [line for line in bad.output.splitlines() if line.strip()]
    assert bad.exit_code == 2 and len(lines) == 1 and "--server" in lines[0], bad.output


def test_seeds_summarise_mean_and_range():
    from dav.experiments.runner import Report, summarise

    reports = [
        Report(metrics={"success": 0.9, "n": 3, "name": "a", "gap": float("nan")}, thesis={}),
        Report(metrics={"success": 0.7, "n": 5, "name": "b", "gap": 1.0}, thesis={}),
        Report(metrics={"success": 0.8, "n": 4, "name": "c", "gap": 2.0}, thesis={}),
    ]
    reports[0].thesis["success"] = 0.91
    doc = summarise("x", False, [0, 1, 2], reports)
    assert doc["metrics"] == {"success": pytest.approx(0.8), "n": 4.0}
    assert doc["range"] == {"success": [0.7, 0.9], "n": [3.0, 5.0]}
    assert doc["thesis"] == {"success": 0.91} and doc["seeds"] == [0, 1, 2]


def test_experiment_over_seeds_writes_each_and_their_summary(tmp_path):
    result = runner.invoke(
        app, ["experiment", "planner-costs", "--quick", "--seeds", "2", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    per_seed = [json.loads((tmp_path / f"seed-{k}" / "results.json").read_text()) for k in (0, 1)]
    assert [d["seed"] for d in per_seed] == [0, 1]
    doc = json.loads((tmp_path / "results.json").read_text())
    values = [d["metrics"]["f_time"] for d in per_seed]
    assert doc["metrics"]["f_time"] == pytest.approx(np.mean(values))
    assert doc["range"]["f_time"] == [min(values), max(values)]
    bad = runner.invoke(app, ["experiment", "planner-costs", "--seeds", "0"])
    assert bad.exit_code == 2 and "--seeds: must be at least 1" in bad.output


def test_experiment_architecture_types_quick_measures_each_claim(tmp_path):
    out = tmp_path / "at"
    result = runner.invoke(app, ["experiment", "architecture-types", "--quick", "--out", str(out)])
    assert result.exit_code == 0, result.output
    m = json.loads((out / "results.json").read_text())["metrics"]
    # Theorem 3.3.1 where its premise holds (a background wider than the classes) ...
    assert (
        m["theorem.spread3.type2.accuracy_at_100"]
        > m["theorem.spread3.type1.accuracy_at_100"] + 0.3
    )
    # ... and not where it does not: Type-1 is as good once the background is as narrow
    assert m["theorem.spread1.type1.accuracy_at_100"] >= m["theorem.spread1.type2.accuracy_at_100"]
    assert m["theorem.spread3.type2.saccades_kept"] >= 0.95  # its own saccade, not the teacher's
    assert m["rehearsal.type4.bumps"] < m["rehearsal.type2.bumps"] / 3
    assert m["delayed.queue6.learned_share"] == 1.0 and m["delayed.queue1.learned_share"] == 0.0
    # both levels' agents learn the sum (chance is 0.25); which is ahead depends on the size
    assert min(m["levels.two.accuracy_at_200"], m["levels.one.accuracy_at_200"]) > 0.45
    for plot in ("theorem", "rehearsal", "delayed", "levels"):
        assert (out / f"{plot}.png").stat().st_size > 10_000
