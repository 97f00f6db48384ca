"""The elbow model against MuJoCo and, with the elbow locked, against the paper's model.

MuJoCo builds its equations of motion from the body tree alone, so agreement of the free
three-link chain (hinges at the feet, shoulder and elbow, joint damping, motors at shoulder and
elbow) is an independent check of the closed form, here integrated both by a plain RK4 of the
accelerations and by the model's own ``advance``. With the elbow locked straight, the model must
reproduce the paper's consistent torque drive (``fallenv.physics.paper.integrator.advance``; the
same check through ``advance`` is in ``test_elbow_integrator.py``).
"""

import math

import numpy as np
import pytest

from fallenv.physics.elbow import dynamics as dyn
from fallenv.physics.elbow import integrator as ix
from fallenv.physics.elbow.contact import ContactParameters
from fallenv.physics.elbow.initial import initial_row as elbow_row
from fallenv.physics.elbow.model import ElbowModelParameters
from fallenv.physics.elbow.muscles import JointRanges
from fallenv.physics.elbow.segments import ChainParameters
from fallenv.physics.elbow.state import Field as EF
from fallenv.physics.paper import integrator as paper_ix
from fallenv.physics.paper.parameters import GroundParameters
from fallenv.physics.paper.scenario import Scenario, initial_row, torque_drive_spec
from fallenv.physics.paper.state import Field as F

mujoco = pytest.importorskip("mujoco")

CHAIN = ChainParameters()
DT = 5e-4


def _mjcf(c: ChainParameters) -> str:
    return f"""
<mujoco>
  <option gravity="0 {-c.g} 0" timestep="{DT}" integrator="RK4"/>
  <worldbody>
    <body name="body1">
      <joint name="feet" type="hinge" axis="0 0 1" damping="{c.c1}"/>
      <inertial pos="{c.a1} 0 0" mass="{c.m1}" diaginertia="6 6 {c.I1}"/>
      <body name="upper_arms" pos="{c.l1} 0 0" euler="0 0 180">
        <joint name="shoulder" type="hinge" axis="0 0 1" damping="{c.c2}"/>
        <inertial pos="{c.a2} 0 0" mass="{c.m2}" diaginertia="0.1 0.1 {c.I2}"/>
        <body name="forearms" pos="{c.l2} 0 0">
          <joint name="elbow" type="hinge" axis="0 0 1" damping="{c.c3}"/>
          <inertial pos="{c.a3} 0 0" mass="{c.m3}" diaginertia="0.1 0.1 {c.I3}"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="shoulder" gear="1" ctrllimited="false"/>
    <motor joint="elbow" gear="1" ctrllimited="false"/>
  </actuator>
</mujoco>
"""


def _rk4(c, s, tau2, tau3, h, n, locked=False):
    def f(s):
        acc = dyn.accelerations(
            c, s[0], s[1], s[2], s[3], s[4], s[5], 0.0, tau2, tau3, 0.0, 0.0, locked
        )
        return np.array([s[1], acc[0], s[3], acc[1], s[5], acc[2]])

    for _ in range(n):
        k1 = f(s)
        k2 = f(s + 0.5 * h * k1)
        k3 = f(s + 0.5 * h * k2)
        k4 = f(s + h * k3)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return s


@pytest.mark.parametrize("tau2, tau3", [(0.0, 0.0), (25.0, -10.0), (-40.0, 30.0)])
def test_free_chain_matches_mujoco(tau2, tau3):
    mj = mujoco.MjModel.from_xml_string(_mjcf(CHAIN))
    data = mujoco.MjData(mj)
    q0, v0 = (math.pi / 2 - 0.1, 0.3, 0.5), (-1.0, 2.0, -3.0)
    data.qpos[:], data.qvel[:] = q0, v0
    data.ctrl[:] = (tau2, tau3)
    n = 1000  # 0.5 s
    for _ in range(n):
        mujoco.mj_step(mj, data)
    theirs = np.r_[data.qpos, data.qvel]
    s = _rk4(CHAIN.record(), np.array([q0[0], v0[0], q0[1], v0[1], q0[2], v0[2]]), tau2, tau3,
             DT, n)  # fmt: skip
    np.testing.assert_allclose(s[[0, 2, 4, 1, 3, 5]], theirs, rtol=0, atol=1e-9)  # ~1e-12
    # The model's own integrator: no contact, no end stops, no muscles, torques as controls.
    nothing = ContactParameters(k=0.0, c=0.0, mu_s=0.0, mu_d=0.0)
    p = ElbowModelParameters(hand=nothing, trunk=nothing, ranges=JointRanges.free())
    row = elbow_row(p, phi1=q0[0], phi2=q0[1], phi3=q0[2], dphi1=v0[0], dphi2=v0[1],
                    dphi3=v0[2])  # fmt: skip
    ix.advance(p.vector(), row, np.array([0.0, 0.0, 0.0, 0.0, tau2, tau3]), DT, n)
    ours = row[[EF.PHI1, EF.PHI2, EF.PHI3, EF.DPHI1, EF.DPHI2, EF.DPHI3]]
    # Its located events (the hand passing the force-free floor, a joint passing a generator's
    # omega_max) split steps that MuJoCo does not: RK4 errors of another size, 1e-10 relative
    # when the chain spins at 100 rad/s.
    np.testing.assert_allclose(ours, theirs, rtol=1e-10, atol=1e-9)
    assert abs(ours[2] - q0[2]) > 0.05, "the elbow must actually move"


@pytest.mark.parametrize("torque", [0.0, 25.0, -40.0])
def test_locked_elbow_equals_the_papers_consistent_torque_drive(torque):
    scenario = Scenario(ground=GroundParameters(0.0, 0.0, 0.0, 0.0), dynamics="consistent")
    drive = torque_drive_spec(stop_stiffness=0.0, stop_damping=0.0)
    row = initial_row(scenario, drive)
    q0 = (math.pi / 2 - 0.1, 0.3, -1.0, 2.0)
    row[[F.PHI1, F.PHI2, F.DPHI1, F.DPHI2]] = q0
    # steps fine enough that the paper's step rule (it splits a fast arm's steps) does not matter
    h, n = 1e-4, 10000
    paper_ix.advance(scenario.model.body, drive, row, torque, h, n)
    s = _rk4(CHAIN.record(), np.array([q0[0], q0[2], q0[1], q0[3], 0.0, 0.0]), torque, 0.0, h,
             n, locked=True)  # fmt: skip
    np.testing.assert_allclose(
        s[[0, 1, 2, 3]], row[[F.PHI1, F.DPHI1, F.PHI2, F.DPHI2]], rtol=0, atol=1e-8
    )
    assert abs(row[F.PHI1] - q0[0]) > 0.1
