"""The consistent variant against MuJoCo: the same two-link chain, integrated by another engine.

Without contact, the consistent equations with a shoulder torque are an ordinary two-link chain
(hinge at the feet, hinge at the shoulder, joint damping, a motor on the shoulder). MuJoCo builds
its equations of motion from the body tree alone, so agreement is an independent check.
"""

import math

import numpy as np
import pytest

from fallenv.physics.paper import integrator as ix
from fallenv.physics.paper.parameters import BodyParameters, GroundParameters
from fallenv.physics.paper.scenario import Scenario, initial_row, torque_drive_spec
from fallenv.physics.paper.state import Field as F

mujoco = pytest.importorskip("mujoco")

B = BodyParameters()
DT = 5e-4

MJCF = f"""
<mujoco>
  <option gravity="0 {-B.g} 0" timestep="{DT}" integrator="RK4"/>
  <worldbody>
    <body name="body1">
      <joint name="feet" type="hinge" axis="0 0 1" damping="{B.c1}"/>
      <inertial pos="{B.a1} 0 0" mass="{B.m1}" diaginertia="6 6 {B.I1}"/>
      <body name="body2" pos="{B.l1} 0 0" euler="0 0 180">
        <joint name="shoulder" type="hinge" axis="0 0 1" damping="{B.c2}"/>
        <inertial pos="{B.a2} 0 0" mass="{B.m2}" diaginertia="0.2 0.2 {B.I2}"/>
      </body>
    </body>
  </worldbody>
  <actuator><motor joint="shoulder" gear="1" ctrllimited="false"/></actuator>
</mujoco>
"""


@pytest.mark.parametrize("torque", [0.0, 25.0, -40.0])
def test_consistent_variant_matches_mujoco(torque):
    mj = mujoco.MjModel.from_xml_string(MJCF)
    data = mujoco.MjData(mj)
    data.qpos[:] = (math.pi / 2 - 0.1, 0.3)
    data.qvel[:] = (-1.0, 2.0)
    data.ctrl[:] = torque

    # No ground force (k = b = 0) and no end stops: the plain chain.
    scenario = Scenario(ground=GroundParameters(0.0, 0.0, 0.0, 0.0), dynamics="consistent")
    drive = torque_drive_spec(stop_stiffness=0.0, stop_damping=0.0)
    row = initial_row(scenario, drive)
    row[[F.PHI1, F.PHI2, F.DPHI1, F.DPHI2]] = (*data.qpos, *data.qvel)

    n = 1000  # 0.5 s
    for _ in range(n):
        mujoco.mj_step(mj, data)
    ix.advance(scenario.model.body, drive, row, torque, DT, n)
    ours = row[[F.PHI1, F.PHI2, F.DPHI1, F.DPHI2]]
    theirs = np.r_[data.qpos, data.qvel]
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-10)  # measured: about 2e-14
    assert abs(ours[0] - (math.pi / 2 - 0.1)) > 0.05, "the chain must actually move"


def test_printed_variant_differs_from_mujoco():
    mj = mujoco.MjModel.from_xml_string(MJCF)
    data = mujoco.MjData(mj)
    data.qpos[:] = (math.pi / 2 - 0.1, 0.3)
    data.qvel[:] = (-1.0, 2.0)
    scenario = Scenario(ground=GroundParameters(0.0, 0.0, 0.0, 0.0), dynamics="paper")
    drive = torque_drive_spec(stop_stiffness=0.0, stop_damping=0.0)
    row = initial_row(scenario, drive)
    row[[F.PHI1, F.PHI2, F.DPHI1, F.DPHI2]] = (*data.qpos, *data.qvel)
    for _ in range(1000):
        mujoco.mj_step(mj, data)
    ix.advance(scenario.model.body, drive, row, 0.0, DT, 1000)
    assert abs(row[F.PHI2] - data.qpos[1]) > 1e-4
