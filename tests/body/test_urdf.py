"""The URDF export: parsed by a standard reader, and Pinocchio's model of it is ours."""

import numpy as np
import pytest
from typer.testing import CliRunner

from dav.body import chain, dynamics
from dav.cli import app

RNG = np.random.default_rng(9)
ENDS = ("left_hand", "right_hand", "left_camera", "right_camera")


@pytest.fixture(scope="module")
def urdf_text():
    result = CliRunner().invoke(app, ["body", "urdf"])
    assert result.exit_code == 0
    return result.output


def test_a_standard_parser_reads_the_tree(urdf_text, tmp_path):
    yourdfpy = pytest.importorskip("yourdfpy")
    path = tmp_path / "dav.urdf"
    path.write_text(urdf_text)
    robot = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=True)
    names = set(robot.actuated_joint_names)
    assert len(names) == 20  # torso 2, arms 2 x 7, neck 3, eye tilt 1
    assert {"torso_pitch", "left_arm_7", "right_arm_1", "eye_tilt"} <= names
    assert set(ENDS) <= set(robot.link_map)


def pinocchio_model(urdf_text):
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(urdf_text)
    return pin, model, model.createData()


def configuration(pin_model, c, values):
    """Our joint values, by name, into Pinocchio's configuration vector."""
    q = np.zeros(pin_model.nq)
    for name, v in zip(c.joints, values, strict=True):
        q[pin_model.joints[pin_model.getJointId(name)].idx_q] = v
    return q


@pytest.mark.parametrize("end", ENDS)
def test_pinocchio_places_every_end_frame_where_our_chains_do(urdf_text, end):
    pin, model, data = pinocchio_model(urdf_text)
    c = chain(end)
    for _ in range(5):
        values = RNG.uniform(-1.5, 1.5, c.n)
        pin.framesForwardKinematics(model, data, configuration(model, c, values))
        np.testing.assert_allclose(
            data.oMf[model.getFrameId(end)].homogeneous, c.fkine(values), atol=1e-12
        )


def test_pinocchios_dynamics_of_the_urdf_are_ours_for_an_arm(urdf_text):
    pin, model, data = pinocchio_model(urdf_text)
    d = dynamics("left_hand")
    arm = [model.joints[model.getJointId(n)].idx_v for n in d.tree.joints[2:]]
    for _ in range(3):
        values = RNG.uniform(-1.5, 1.5, d.n)
        q = configuration(model, d.tree, values)
        # the arm's joints carry only the arm's links: their block of M and their gravity
        # torques are the serial chain's whatever the rest of the tree weighs
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(M[np.ix_(arm, arm)], d.inertia(values)[2:, 2:], atol=1e-10)
        g = pin.computeGeneralizedGravity(model, data, q)
        np.testing.assert_allclose(g[arm], d.gravity_torques(values)[2:], atol=1e-10)


def test_pinocchios_dynamics_of_the_urdf_are_our_upper_body_trees(urdf_text):
    pin, model, data = pinocchio_model(urdf_text)
    d = dynamics("upper_body")
    idx = [model.joints[model.getJointId(n)].idx_v for n in d.tree.joints]
    assert sorted(idx) == list(range(model.nv))  # the same 20 joints
    for _ in range(3):
        values, qd, qdd = (RNG.uniform(-1.5, 1.5, d.n) for _ in range(3))
        q, v, a = (configuration(model, d.tree, x) for x in (values, qd, qdd))
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        D, C, g = d.terms(values, qd)
        np.testing.assert_allclose(D, M[np.ix_(idx, idx)], atol=1e-10)
        np.testing.assert_allclose(
            g, pin.computeGeneralizedGravity(model, data, q)[idx], atol=1e-10
        )
        np.testing.assert_allclose(
            d.inverse(values, qd, qdd), pin.rnea(model, data, q, v, a)[idx], atol=1e-9
        )
        np.testing.assert_allclose(
            C @ qd, pin.computeCoriolisMatrix(model, data, q, v)[np.ix_(idx, idx)] @ qd, atol=1e-9
        )


def test_body_show_draws_a_pose_and_names_bad_input(tmp_path):
    runner = CliRunner()
    out = tmp_path / "body.png"
    result = runner.invoke(
        app, ["body", "show", "--pose", "reach", "--q", "neck_yaw=0.3", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 20_000
    for args, named in (
        (["--pose", "dance"], "unknown pose 'dance'"),
        (["--q", "elbow=1"], "no joint 'elbow'"),
        (["--q", "neck_yaw"], "expected NAME=RADIANS"),
    ):
        result = runner.invoke(app, ["body", "show", *args, "--out", str(out)])
        assert result.exit_code == 2 and named in result.output, result.output
