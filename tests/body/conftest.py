"""The independent implementations the body's tests compare against, built from our D-H rows
and inertias (skipped where they are not installed: ``make install-oracles``)."""

import numpy as np
import pytest


@pytest.fixture
def pinocchio_of():
    """``build(chain, inertias=None) -> (pin, model, end frame id)``."""
    pin = pytest.importorskip("pinocchio")

    def build(c, inertias=None):
        model = pin.Model()
        parent, placement = 0, pin.SE3(c.base[:3, :3], c.base[:3, 3])
        for i, link in enumerate(c.links):  # joint i turns about z_{i-1}
            parent = model.addJoint(parent, pin.JointModelRZ(), placement, link.joint)
            rx = pin.utils.rotate("x", link.alpha)
            # then Tz(d) Tx(a) Rx(alpha) to the link's frame i
            placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, link.d])) * pin.SE3(
                rx, np.array([link.a, 0.0, 0.0])
            )
            if inertias is not None:
                k = inertias[i]
                com = placement.rotation @ k.com + placement.translation
                tensor = placement.rotation @ k.inertia @ placement.rotation.T
                model.appendBodyToJoint(
                    parent, pin.Inertia(k.mass, com, tensor), pin.SE3.Identity()
                )
        end = model.addFrame(pin.Frame("end", parent, 0, placement, pin.FrameType.OP_FRAME))
        return pin, model, end

    return build
