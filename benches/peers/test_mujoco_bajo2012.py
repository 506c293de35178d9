#!/usr/bin/env python3
"""Checks of mujoco_bajo2012.py against independent routes: closed forms, limits, MuJoCo's own
kinematics of the generated model, and the mechanics of a pure moment.

Run `python benches/peers/test_mujoco_bajo2012.py` (or pytest on this file); outside CI, like
the peer itself.
"""

from __future__ import annotations

import math
import sys

import mujoco
import numpy as np

import mujoco_bajo2012 as peer

SEGMENTS = peer.load_robot(peer.ROBOT_FILE)
LAYOUT = peer.Layout(SEGMENTS)
PATHS = LAYOUT.paths(SEGMENTS)
N = len(SEGMENTS)


def model(dt_s: float = 0.005) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(
        peer.mjcf(SEGMENTS, dt_s, "pi", 0.0, False, "implicitfast", 2 * dt_s)
    )


def bent_in_xz(*bends_rad: float) -> np.ndarray:
    """ψ with every segment bending in the x–z plane (δ = 0) by the given β = θ0 − θ_L."""
    return np.array([[[peer.THETA_0 - b, 0.0] for b in bends_rad[:N]]])


def test_quintic_holds_its_ends_and_passes_half_way_at_half_time():
    psi = peer.quintic_psi(np.array([0.0, 2.5, 5.0, 7.0]), N)
    start = np.radians(peer.PAPER_PSI_START_DEG).reshape(3, 2)[:N]
    end = np.radians(peer.PAPER_PSI_END_DEG).reshape(3, 2)[:N]
    assert np.allclose(psi[0], start) and np.allclose(psi[2], end) and np.allclose(psi[3], end)
    assert np.allclose(psi[1], 0.5 * (start + end))  # s(1/2) = 1/2 by symmetry


def test_quintic_is_at_rest_at_both_ends():
    h = 1e-4
    ahead = peer.quintic_psi(np.array([h, 5.0 + h]), N)
    behind = peer.quintic_psi(np.array([-h, 5.0 - h]), N)
    rate = (ahead - behind) / (2 * h)  # central differences
    assert np.abs(rate).max() < 1e-6, rate


def test_calibrated_lengths_tend_to_eq_13_as_the_bend_vanishes():
    # l_i(ψ) − l_i(straight) → q_i = r(θ_L − θ0)cos(δ + φ_i); central routing: G = I.
    beta = 1e-5
    deltas = [0.7, -1.1, 2.0]
    bent = np.array([[[peer.THETA_0 - beta, deltas[k]] for k in range(N)]])
    straight = bent_in_xz(*[0.0] * N)
    lengths = [
        peer.tendon_lengths_m(LAYOUT, PATHS, *peer.equal_gap_poses(SEGMENTS, LAYOUT, psi))[0]
        for psi in (bent, straight)
    ]
    q = []
    for p in PATHS:
        seg = SEGMENTS[p["segment"] - 1]
        phi = peer.hole_angle_rad(seg, p["index"])
        q.append(seg["pitch_radius_m"] * -beta * math.cos(deltas[p["segment"] - 1] + phi))
    q = np.array(q)
    miss = np.abs(lengths[0] - lengths[1] - q).max() / np.abs(q).max()
    assert miss < 1e-3, miss


def test_the_models_tendons_and_disks_are_where_the_command_assumes():
    # MuJoCo's own kinematics of the generated MJCF: every gap of segment k turned by its α about
    # ŷ (δ = 0: one hinge per gap), its tendon lengths and disk centres are equal_gap_poses'.
    m = model()
    d = mujoco.MjData(m)
    psi = bent_in_xz(0.6, -0.4, 0.9)
    for g in range(1, LAYOUT.n):
        k, _ = LAYOUT.owner[g]
        alpha = (peer.THETA_0 - psi[0, k - 1, 0]) / SEGMENTS[k - 1]["disks"]
        d.qpos[m.joint(f"gap{g}_y").qposadr[0]] = alpha
    mujoco.mj_forward(m, d)
    r, p = peer.equal_gap_poses(SEGMENTS, LAYOUT, psi)
    assert np.abs(d.ten_length - peer.tendon_lengths_m(LAYOUT, PATHS, r, p)[0]).max() < 1e-12
    xpos = np.array([d.xpos[m.body(f"disk{g}").id] for g in range(LAYOUT.n)])
    assert np.abs(xpos - p[0]).max() < 1e-12


def test_alternating_hinge_orders_cancel_the_gimbal_twist():
    # Segment 1 at the final ψ (β = 45°, δ = 45°), each gap's two hinges at their first-order
    # share α·(sin δ, cos δ): one gap's Rx(a)·Ry(b) twists by ½ab (0.18° here) against the
    # ball joint's in-plane turn; alternating the order cancels it pair by pair, so the seven
    # gaps leave one gap's twist (with one order throughout, seven: 1.3°).
    m = model()
    d = mujoco.MjData(m)
    beta, delta = math.radians(45.0), math.radians(45.0)
    psi = np.array([[[peer.THETA_0 - beta, delta]] + [[peer.THETA_0, 0.0]] * (N - 1)])
    alpha = beta / SEGMENTS[0]["disks"]
    for g in range(1, SEGMENTS[0]["disks"] + 1):
        d.qpos[m.joint(f"gap{g}_x").qposadr[0]] = alpha * math.sin(delta)
        d.qpos[m.joint(f"gap{g}_y").qposadr[0]] = alpha * math.cos(delta)
    mujoco.mj_kinematics(m, d)
    r, _ = peer.equal_gap_poses(SEGMENTS, LAYOUT, psi)
    end = SEGMENTS[0]["disks"]
    got = d.xmat[m.body(f"disk{end}").id].reshape(3, 3)
    miss = math.acos(min(1.0, (np.trace(r[0, end].T @ got) - 1) / 2))
    one_gap = 0.5 * (alpha * math.sin(delta)) * (alpha * math.cos(delta))
    assert miss < 1.2 * one_gap, (math.degrees(miss), math.degrees(one_gap))


def test_the_arc_and_the_chain_meet_as_the_bend_shrinks():
    # The chain's disk centres are p·cos(α/2) apart where the arc's chord is p·sinc(α/2): the
    # tips differ by O(α²) (docs/physics.md, "Mechanics checks": 0.13 mm at bajo2012's tip),
    # so half the bend quarters the miss.
    def miss(scale: float) -> float:
        psi = bent_in_xz(0.6 * scale, -0.4 * scale, 0.9 * scale)
        _, p = peer.equal_gap_poses(SEGMENTS, LAYOUT, psi)
        _, tip = peer.disk_in_world(SEGMENTS, psi, N, SEGMENTS[-1]["disks"])
        return float(np.linalg.norm(p[0, -1] - tip[0]))

    full, half = miss(1.0), miss(0.5)
    assert full < 2e-4 and 3.5 < full / half < 4.5, (full, half)


def test_the_closed_form_arc_is_straight_at_zero_bend():
    _, p = peer.disk_in_world(SEGMENTS, bent_in_xz(0.0, 0.0, 0.0), N, SEGMENTS[-1]["disks"])
    total = sum(s["length_m"] for s in SEGMENTS)
    assert np.abs(p[0] - [0.0, 0.0, total]).max() < 1e-15


def test_the_rod_lies_across_the_disks_motion_touching_its_rim():
    a_m, b_m, radius = peer.hit_rod(SEGMENTS)
    rod = peer.ROD
    at = peer.quintic_psi(np.array([rod["at_s"], rod["at_s"] + 1e-3]), N)
    r, p = peer.disk_in_world(SEGMENTS, at, rod["segment"], rod["disk"])
    axis = (b_m - a_m) / np.linalg.norm(b_m - a_m)
    centre = 0.5 * (a_m + b_m)
    motion = p[1] - p[0]
    rim = SEGMENTS[rod["segment"] - 1]["radius_m"]
    assert abs(axis @ (r[0] @ [0.0, 0.0, 1.0])) < 1e-12  # in the disk's plane
    assert abs(axis @ motion) < 1e-12 * np.linalg.norm(motion)  # across the motion
    assert abs(np.linalg.norm(centre - p[0]) - rim - radius) < 1e-12  # surface at the rim
    assert (centre - p[0]) @ motion > 0  # on the side the disk moves to
    assert abs(np.linalg.norm(b_m - a_m) - rod["length_m"]) < 1e-15


def test_disks_weigh_a_steel_cylinder():
    m = model()
    for g in range(1, LAYOUT.n):
        want = peer.DENSITY_KG_M3 * math.pi * LAYOUT.radius[g] ** 2 * LAYOUT.height[g]
        assert abs(m.body_mass[m.body(f"disk{g}").id] / want - 1) < 1e-12


def test_a_pure_moment_bends_every_gap_by_m_over_k():
    # Actuators off, 4 mN·m about y on the last disk: the moment is the same across every gap,
    # so each gap of segment k turns M/k_k, k_k = EI_k/pitch_k (axode's tests/sim.rs check).
    m = model()
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION
    d = mujoco.MjData(m)
    moment = 4e-3
    d.xfrc_applied[m.body(f"disk{LAYOUT.n - 1}").id, 3:] = [0.0, moment, 0.0]
    for _ in range(int(3.0 / m.opt.timestep)):  # 30 gap damping time constants
        mujoco.mj_step(m, d)
    for g in range(1, LAYOUT.n):
        k, _ = LAYOUT.owner[g]
        k_gap = SEGMENTS[k - 1]["ei_n_m2"] / LAYOUT.pitch[g]
        y = d.qpos[m.joint(f"gap{g}_y").qposadr[0]]
        x = d.qpos[m.joint(f"gap{g}_x").qposadr[0]]
        assert abs(y / (moment / k_gap) - 1) < 1e-3, (g, y, moment / k_gap)
        assert abs(x) < 1e-9, (g, x)


if __name__ == "__main__":
    tests = [(name, f) for name, f in sorted(globals().items()) if name.startswith("test_")]
    failed = 0
    for name, test in tests:
        try:
            test()
            print(f"ok   {name}")
        except AssertionError as e:
            failed += 1
            print(f"FAIL {name}: {e}")
    sys.exit(1 if failed else 0)
