#!/usr/bin/env python3
"""A MuJoCo peer of axode's bajo2012 chain: the same robot, command and step, timed beside axode.

Issue 17 item 5: keep an equivalent MuJoCo model of the paper's robot so that the speed ratio
between the two engines can be re-measured by anyone (benches/peers/README.md says how; the
figures are in docs/measurements.md, "MuJoCo beside axode (benches/peers)"). Run outside CI.

Everything about the robot is read from scenes/robots/bajo2012.toml (no copied numbers); the
simulation settings are axode's `SimConfig` defaults (src/sim/config.rs), repeated below because
a Python script cannot read a Rust `Default`; the command is the paper's quintic of src/synth.rs.

The model, gap by gap as src/sim/build.rs and src/sim/skeleton.rs build it:
- one steel cylinder per disk (the file's radius and height, 7900 kg/m³), disk j of a segment at
  sigma = j·L/N, the base disk fixed; gravity off (assumption A1);
- per gap two hinges at the middle of the gap (bending about the disk's x and y), springs
  k = EI/pitch, damping k·gap_damping_s, armature k·armature_time_s²; no twist hinge: twist is
  locked, as axode's stiff twist spring (100 k) holds it. The two hinges' order alternates from
  gap to gap, which cancels the ½ab twist a pair of hinges makes (1.2° at segment 1's end at the
  final ψ with one order throughout; test_mujoco_bajo2012.py);
- one spatial tendon per backbone through a site at its hole (pitch radius, phase + i·120°) on
  the top and bottom face of every disk it passes, from the first disk it leaves to its
  segment's end disk. Central routing: a backbone of segment k > 1 runs up the proximal
  segments' central tube, whose length does not change as they bend, and leaves it at segment
  k's base disk, so its tendon starts there (axode's `ActuatorPath`, src/sim/actuation.rs).
  axode also pulls that exit disk down the tube with the line's tension; that force is left out
  (a spatial tendon has no such term), and the three push-pull backbones' tensions, whose sum
  it is, nearly cancel;
- one actuator per tendon standing in for axode's length servo (src/sim/simulator/servo.rs),
  commanded to the calibrated length of ψ(t): the tendon's length in the chain whose every gap of
  segment k bends by (θ0 − θ_L)/N about Rz(−δ)·ŷ (axode's `calibrated_lengths_m`; eq (13)'s
  q = r(θ_L − θ0)cos(δ + φ_i) is its continuous-backbone limit, docs/design.md).

The servo (`--servo`, see benches/peers/README.md for why "pi" is the default):
- "pi": MuJoCo's pid actuator, kp = actuator_gain·k_len and ki = actuator_integral_per_s·k_len
  with k_len = (EI/L)/r², axode's gains. axode integrates only the differential part of each
  error (the error minus its segment's mean); MuJoCo's integral takes the whole error, so the
  common mode is integrated too.
- "p": a position actuator, kp = `--kp-factor`·k_len, no integral (the static error is load/kp).

The rod (benches/sim.rs's contact case) is a capsule; disks touch it, never each other. Contacts
are MuJoCo's soft constraints with the stiffest time constant it admits, 2 steps
(`--contact-timeconst-dt`); axode's are stiffer (3000 Hz).
"""

from __future__ import annotations

import argparse
import math
import pathlib
import re
import resource
import subprocess
import sys
import time
import tomllib

import mujoco
import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
ROBOT_FILE = REPO / "scenes" / "robots" / "bajo2012.toml"

# axode's SimConfig defaults (src/sim/config.rs).
DENSITY_KG_M3 = 7900.0
GAP_DAMPING_S = 0.1
ARMATURE_TIME_S = 3.4e-3
ACTUATOR_GAIN = 1.5
ACTUATOR_INTEGRAL_PER_S = 7.5
MAX_SPEED_M_S = 5.0
MAX_TURN_PER_STEP_RAD = 1.0  # src/sim/simulator/mod.rs
ROD_FRICTION = 0.5  # src/sim/placement.rs, rod_across_motion

# The paper's quintic (src/synth.rs, QuinticTrajectory::paper(3, 0.0)): θ_L, δ per segment, deg.
PAPER_PSI_START_DEG = [72.0, 0.0, 72.0, 0.0, 72.0, 45.0]
PAPER_PSI_END_DEG = [45.0, 45.0, 45.0, -45.0, 45.0, 45.0]
PAPER_DURATION_S = 5.0
THETA_0 = math.pi / 2

# benches/sim.rs, "with a rod contact": hit_rod(robot, ψ, segment 2, disk 4, at 2.2 s,
# radius 3 mm, length 60 mm).
ROD = dict(segment=2, disk=4, at_s=2.2, radius_m=0.003, length_m=0.06)


# ---------------------------------------------------------------------------------------------
# The robot file and the chain's layout (src/robot, src/sim/build.rs `Layout`).


def load_robot(path: pathlib.Path) -> list[dict]:
    """The segments of a robot file in SI units (src/robot/load: key suffixes give the units)."""
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    segments = []
    for n, s in enumerate(doc["segment"], start=1):
        a = s["actuation"]
        if a["kind"] != "backbone" or a["routing"] != "central" or a["drive"] != "push-pull":
            sys.exit(f"{path}: segment {n}: the peer models push-pull backbones, central routing")
        if s.get("skeleton", "ball") != "ball":
            sys.exit(f"{path}: segment {n}: skeleton: the peer models ball-joint gaps only")
        segments.append(
            dict(
                length_m=s["length_mm"] * 1e-3,
                disks=s["disks"],
                height_m=s["disk_height_mm"] * 1e-3,
                radius_m=s["disk_radius_mm"] * 1e-3,
                ei_n_m2=s["bending_stiffness_n_m2"],
                count=a["count"],
                pitch_radius_m=a["pitch_radius_mm"] * 1e-3,
                phase_rad=math.radians(a["phase_deg"]),
            )
        )
    return segments


def hole_angle_rad(seg: dict, i: int) -> float:
    """φ_i = phase + i·2π/m (src/robot/model.rs `spaced_angle_rad`)."""
    return seg["phase_rad"] + i * 2 * math.pi / seg["count"]


class Layout:
    """Global disk g = 0 is the base disk, then segment 1's disks, segment 2's, ... (the end disk
    of segment k is the base disk of k + 1); pitch[g] is the pitch of the gap below disk g."""

    def __init__(self, segments: list[dict]):
        self.segment_start, self.owner = [], [(0, 0)]
        self.height = [segments[0]["height_m"]]
        self.radius = [segments[0]["radius_m"]]
        self.pitch = [0.0]
        for k, seg in enumerate(segments, start=1):
            self.segment_start.append(len(self.owner) - 1)
            for j in range(1, seg["disks"] + 1):
                self.owner.append((k, j))
                self.height.append(seg["height_m"])
                self.radius.append(seg["radius_m"])
                self.pitch.append(seg["length_m"] / seg["disks"])
        self.n = len(self.owner)

    def paths(self, segments: list[dict]) -> list[dict]:
        """Every backbone, segment by segment: the disks it passes (central routing: segment k's
        from its base disk) and its hole in the disk frame."""
        out = []
        for k, seg in enumerate(segments, start=1):
            first = self.segment_start[k - 1]
            last = first + seg["disks"]
            for i in range(seg["count"]):
                phi = hole_angle_rad(seg, i)
                r = seg["pitch_radius_m"]
                out.append(
                    dict(
                        segment=k,
                        index=i,
                        disks=list(range(first, last + 1)),
                        hole=(r * math.cos(phi), r * math.sin(phi)),
                        k_len=seg["ei_n_m2"] / seg["length_m"] / (r * r),
                    )
                )
        return out


# ---------------------------------------------------------------------------------------------
# Rotations, batched over time: arrays (..., 3, 3).


def rot_about(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation by `angle` (shape T) about unit `axis` (shape T×3)."""
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    zero = np.zeros_like(x)
    k = np.stack([zero, -z, y, z, zero, -x, -y, x, zero], axis=-1).reshape(axis.shape[:-1] + (3, 3))
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def rot_z(angle: np.ndarray) -> np.ndarray:
    return rot_about(np.broadcast_to([0.0, 0.0, 1.0], np.shape(angle) + (3,)), np.asarray(angle))


def rot_y(angle: np.ndarray) -> np.ndarray:
    return rot_about(np.broadcast_to([0.0, 1.0, 0.0], np.shape(angle) + (3,)), np.asarray(angle))


# ---------------------------------------------------------------------------------------------
# The command: ψ(t), the calibrated lengths, the kinematic model.


def quintic_psi(t_s: np.ndarray, n_segments: int) -> np.ndarray:
    """ψ(t) of the paper's quintic, shape T × n × 2 (θ_L, δ in rad); src/synth.rs: s = 10τ³ −
    15τ⁴ + 6τ⁵, τ = t/5 s clamped to [0, 1]; segments beyond the third take the third's values."""
    start = np.radians(PAPER_PSI_START_DEG).reshape(3, 2)
    end = np.radians(PAPER_PSI_END_DEG).reshape(3, 2)
    pick = [min(i, 2) for i in range(n_segments)]
    tau = np.clip(np.asarray(t_s) / PAPER_DURATION_S, 0.0, 1.0)
    s = tau**3 * (10 - 15 * tau + 6 * tau * tau)
    return start[pick] + s[:, None, None] * (end[pick] - start[pick])


def equal_gap_poses(segments: list[dict], layout: Layout, psi: np.ndarray):
    """Disk poses (R: T×G×3×3, p: T×G×3) of the chain whose every gap of segment k turns by
    α = (θ0 − θ_L)/N about u = (sin δ, cos δ, 0) at the middle of the gap (src/sim/actuation.rs
    `equal_gap_poses`, ball skeleton)."""
    t = psi.shape[0]
    r = np.zeros((t, layout.n, 3, 3))
    p = np.zeros((t, layout.n, 3))
    r[:, 0] = np.eye(3)
    for g in range(1, layout.n):
        k, _ = layout.owner[g]
        theta_l, delta = psi[:, k - 1, 0], psi[:, k - 1, 1]
        alpha = (THETA_0 - theta_l) / segments[k - 1]["disks"]
        axis = np.stack([np.sin(delta), np.cos(delta), np.zeros_like(delta)], axis=-1)
        bend = rot_about(axis, alpha)
        half = np.array([0.0, 0.0, 0.5 * layout.pitch[g]])
        r_prev = r[:, g - 1]
        p[:, g] = p[:, g - 1] + r_prev @ half + (r_prev @ bend) @ half
        r[:, g] = r_prev @ bend
    return r, p


def tendon_lengths_m(layout: Layout, paths: list[dict], r: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Each tendon's length through its sites for disk poses (r, p), shape T × n_paths: the
    pieces across the gaps (top hole of the lower disk to bottom hole of the upper) plus the
    disk heights it crosses between its first and last disk (MuJoCo measures those too)."""
    out = np.zeros((r.shape[0], len(paths)))
    for a, path in enumerate(paths):
        hx, hy = path["hole"]
        for lo, up in zip(path["disks"], path["disks"][1:]):
            top = np.array([hx, hy, 0.5 * layout.height[lo]])
            bottom = np.array([hx, hy, -0.5 * layout.height[up]])
            a_pt = p[:, lo] + r[:, lo] @ top
            b_pt = p[:, up] + r[:, up] @ bottom
            out[:, a] += np.linalg.norm(b_pt - a_pt, axis=-1)
        out[:, a] += sum(layout.height[g] for g in path["disks"][1:-1])
    return out


def disk_in_world(segments: list[dict], psi: np.ndarray, segment: int, j: int):
    """Pose (R, p) of disk j of `segment` on the constant-curvature model at ψ (T × n × 2): the
    closed-form circle of src/kinematics/arc.rs, p = Rz(−δ)·(L/β)·[1 − cos a, 0, sin a],
    R = Rz(−δ)·Ry(a)·Rz(δ), a = β·σ/L, β = θ0 − θ_L; segments composed base to tip."""
    t = psi.shape[0]
    r_w = np.broadcast_to(np.eye(3), (t, 3, 3)).copy()
    p_w = np.zeros((t, 3))
    for k in range(1, segment + 1):
        seg = segments[k - 1]
        n = j if k == segment else seg["disks"]
        sigma = n * seg["length_m"] / seg["disks"]
        if sigma == 0.0:
            continue
        beta, delta = THETA_0 - psi[:, k - 1, 0], psi[:, k - 1, 1]
        a = beta * sigma / seg["length_m"]
        safe = np.where(np.abs(a) < 1e-12, 1.0, a)
        # σ(1 − cos a)/a and σ sin a/a, with their straight limits 0 and σ.
        x = np.where(np.abs(a) < 1e-12, 0.0, sigma * (1 - np.cos(a)) / safe)
        z = np.where(np.abs(a) < 1e-12, sigma, sigma * np.sin(a) / safe)
        local_p = (rot_z(-delta) @ np.stack([x, np.zeros_like(x), z], axis=-1)[..., None])[..., 0]
        local_r = rot_z(-delta) @ rot_y(a) @ rot_z(delta)
        p_w = p_w + (r_w @ local_p[..., None])[..., 0]
        r_w = r_w @ local_r
    return r_w, p_w


def hit_rod(segments: list[dict]):
    """The rod of benches/sim.rs (src/sim/placement.rs `hit_rod`): in the disk's plane, across its
    motion over the next millisecond at `at_s` on the model, touching its rim on the side it
    moves to. Returns the rod's end points and radius, m."""
    seg_k, disk, at_s = ROD["segment"], ROD["disk"], ROD["at_s"]
    psi = quintic_psi(np.array([at_s, at_s + 1e-3]), len(segments))
    r, p = disk_in_world(segments, psi, seg_k, disk)
    motion = p[1] - p[0]
    disk_axis = r[0] @ np.array([0.0, 0.0, 1.0])
    axis = np.cross(motion, disk_axis)
    axis /= np.linalg.norm(axis)  # the quintic moves this disk across its axis at 2.2 s
    across = motion - axis * (axis @ motion)
    across /= np.linalg.norm(across)
    rim = segments[seg_k - 1]["radius_m"]
    centre = p[0] + across * (rim + ROD["radius_m"])
    half = 0.5 * ROD["length_m"] * axis
    return centre - half, centre + half, ROD["radius_m"]


# ---------------------------------------------------------------------------------------------
# The MJCF.


def fmt(v) -> str:
    """Numbers as MJCF writes them, to the last bit."""
    return " ".join(f"{x:.17g}" for x in np.atleast_1d(v))


def mjcf(
    segments: list[dict],
    dt_s: float,
    servo: str,
    kp_factor: float,
    rod: bool,
    integrator: str,
    contact_timeconst_s: float,
) -> str:
    """The MJCF of the chain at step `dt_s` with the given servo, with the rod or free."""
    layout = Layout(segments)
    paths = layout.paths(segments)
    sites = {g: [] for g in range(layout.n)}
    for a, path in enumerate(paths):
        hx, hy = path["hole"]
        for g in path["disks"]:
            half = 0.5 * layout.height[g]
            if g != path["disks"][-1]:
                sites[g].append(
                    f'<site name="t{a}_top{g}" pos="{fmt([hx, hy, half])}" size="2e-4"/>'
                )
            if g != path["disks"][0]:
                sites[g].append(
                    f'<site name="t{a}_bot{g}" pos="{fmt([hx, hy, -half])}" size="2e-4"/>'
                )

    def disk_geom(g: int) -> str:
        # Disks collide with the rod only (contype 1 meets conaffinity 1 of the rod), never with
        # each other (axode's DISK_GROUP).
        return (
            f'<geom type="cylinder" size="{fmt([layout.radius[g], 0.5 * layout.height[g]])}" '
            f'density="{DENSITY_KG_M3}" contype="1" conaffinity="2" friction="{ROD_FRICTION}"/>'
        )

    body = ['<body name="disk0">', disk_geom(0), *sites[0]]
    for g in range(1, layout.n):
        k, _ = layout.owner[g]
        seg = segments[k - 1]
        kg = seg["ei_n_m2"] / layout.pitch[g]
        joint = (
            f'stiffness="{kg:.17g}" damping="{kg * GAP_DAMPING_S:.17g}" '
            f'armature="{kg * ARMATURE_TIME_S**2:.17g}" pos="0 0 {-0.5 * layout.pitch[g]:.17g}"'
        )
        hinges = [
            f'<joint name="gap{g}_x" type="hinge" axis="1 0 0" {joint}/>',
            f'<joint name="gap{g}_y" type="hinge" axis="0 1 0" {joint}/>',
        ]
        # Two hinges turn by Rx(a)·Ry(b) = exp(aX + bY + ½ab·Z + ...): a twist of ½ab per gap
        # that the ball joint's in-plane rotation does not have (1.2° at segment 1's end at the
        # final ψ). Ry(b)·Rx(a) twists by −½ab, so alternating the order cancels it pair by pair.
        if g % 2 == 0:
            hinges.reverse()
        body += [
            f'<body name="disk{g}" pos="0 0 {layout.pitch[g]:.17g}">',
            *hinges,
            disk_geom(g),
            *sites[g],
        ]
    body += ["</body>"] * layout.n

    tendons, actuators = [], []
    for a, path in enumerate(paths):
        names = []
        for g in path["disks"]:
            if g != path["disks"][0]:
                names.append(f"t{a}_bot{g}")
            if g != path["disks"][-1]:
                names.append(f"t{a}_top{g}")
        tendons.append(
            f'<spatial name="b{path["segment"]}{path["index"]}">'
            + "".join(f'<site site="{n}"/>' for n in names)
            + "</spatial>"
        )
        kl = path["k_len"]
        if servo == "pi":
            actuators.append(
                f'<pid tendon="b{path["segment"]}{path["index"]}" '
                f'kp="{ACTUATOR_GAIN * kl:.17g}" ki="{ACTUATOR_INTEGRAL_PER_S * kl:.17g}" '
                f'input="pos"/>'
            )
        else:
            actuators.append(
                f'<position tendon="b{path["segment"]}{path["index"]}" kp="{kp_factor * kl:.17g}"/>'
            )

    rod_geom = ""
    if rod:
        a_m, b_m, radius = hit_rod(segments)
        rod_geom = (
            f'<geom name="rod" type="capsule" fromto="{fmt(np.concatenate([a_m, b_m]))}" '
            f'size="{radius:.17g}" contype="2" conaffinity="1" friction="{ROD_FRICTION}"/>'
        )

    return "\n".join(
        [
            '<mujoco model="bajo2012-peer">',
            f'<option timestep="{dt_s:.17g}" gravity="0 0 0" integrator="{integrator}"/>',
            f'<default><geom solref="{contact_timeconst_s:.17g} 1"/></default>',
            "<worldbody>",
            rod_geom,
            *body,
            "</worldbody>",
            "<tendon>",
            *tendons,
            "</tendon>",
            "<actuator>",
            *actuators,
            "</actuator>",
            "</mujoco>",
        ]
    )


# ---------------------------------------------------------------------------------------------
# Runs.


def command_table(segments: list[dict], dt_s: float, seconds: float) -> np.ndarray:
    """The commanded tendon lengths at the start of every step (axode's `sim_speed` commands
    ψ(t) before each step), shape steps × tendons."""
    layout = Layout(segments)
    paths = layout.paths(segments)
    steps = math.ceil(seconds / dt_s - 1e-9)
    t = np.arange(steps) * dt_s
    r, p = equal_gap_poses(segments, layout, quintic_psi(t, len(segments)))
    return tendon_lengths_m(layout, paths, r, p)


def timed_run(model: mujoco.MjModel, table: np.ndarray) -> float:
    """Wall seconds of the bare mj_step loop (one thread), the command written before each step."""
    data = mujoco.MjData(model)
    ctrl = data.ctrl
    step = mujoco.mj_step
    t0 = time.perf_counter()
    for row in table:
        ctrl[:] = row
        step(model, data)
    return time.perf_counter() - t0


def checked_run(model: mujoco.MjModel, table: np.ndarray, segments: list[dict]) -> dict:
    """The same run untimed, checked after every step against axode's divergence bounds: finite
    state, no disk centre faster than 5 m/s, no disk turning faster than min(5 m/s / r, 1 rad/dt).
    Returns whether it held, the peaks, and the tip's distance from the kinematic model's tip at
    the final ψ."""
    layout = Layout(segments)
    data = mujoco.MjData(model)
    dt = model.opt.timestep
    bodies = [model.body(f"disk{g}").id for g in range(1, layout.n)]
    radius = np.array(layout.radius[1:])
    max_rate = np.minimum(MAX_SPEED_M_S / radius, MAX_TURN_PER_STEP_RAD / dt)
    mujoco.mj_kinematics(model, data)
    prev = data.xpos[bodies].copy()
    peak_v = peak_w = 0.0
    stable, why = True, ""
    first_contact_s, contact_steps, depth_m = None, 0, 0.0
    for n, row in enumerate(table):
        data.ctrl[:] = row
        mujoco.mj_step(model, data)
        if data.ncon:
            # The contacts of this step (found before its integration).
            first_contact_s = n * dt if first_contact_s is None else first_contact_s
            contact_steps += 1
            depth_m = max(depth_m, -float(data.contact.dist[: data.ncon].min()))
        mujoco.mj_kinematics(model, data)
        x = data.xpos[bodies]
        v = np.linalg.norm(x - prev, axis=1) / dt
        prev = x.copy()
        w = np.linalg.norm(data.qvel.reshape(-1, 2), axis=1)  # bound on |ω| gap by gap
        # A disk's angular speed is at most the sum of its gaps' below it.
        w_disk = np.cumsum(w)
        peak_v, peak_w = max(peak_v, float(v.max())), max(peak_w, float(w_disk.max()))
        if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
            stable, why = False, f"non-finite state at step {n}"
            break
        if v.max() > MAX_SPEED_M_S:
            stable, why = False, f"disk at {v.max():.3g} m/s at step {n}"
            break
        if (w_disk > max_rate).any():
            # The per-gap sum overestimates ω; take the exact one before calling it diverged.
            exact = np.array([np.linalg.norm(body_angvel(model, data, b)) for b in bodies])
            if (exact > max_rate).any():
                stable, why = False, f"disk turning at {exact.max():.3g} rad/s at step {n}"
                break
    tip_err_mm = float("nan")
    if stable:
        psi_end = quintic_psi(np.array([len(table) * dt]), len(segments))
        _, p_tip = disk_in_world(segments, psi_end, len(segments), segments[-1]["disks"])
        tip_err_mm = 1e3 * float(np.linalg.norm(data.xpos[bodies[-1]] - p_tip[0]))
    return dict(
        stable=stable,
        why=why,
        peak_v=peak_v,
        peak_w=peak_w,
        tip_err_mm=tip_err_mm,
        first_contact_s=first_contact_s,
        contact_s=contact_steps * dt,
        depth_m=depth_m,
    )


def body_angvel(model, data, body: int) -> np.ndarray:
    res = np.zeros(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, res, 0)
    return res[:3]


def axode_rtf(binary: pathlib.Path, dt_s: float, seconds: float) -> float:
    """axode's `examples/sim_speed DT SECONDS` (the paper's quintic, free), run from the repository
    root (it opens scenes/robots/bajo2012.toml there); its "N.Nx real time"."""
    out = subprocess.run(
        [str(binary), f"{dt_s}", f"{seconds}"], cwd=REPO, check=True, capture_output=True, text=True
    ).stdout
    m = re.search(r"([0-9.]+)x real time", out)
    if not m:
        sys.exit(f"{binary}: no 'N.Nx real time' in its output: {out!r}")
    return float(m.group(1))


def axode_trial_rtf(binary: pathlib.Path, scene: str) -> tuple[float, float]:
    """A whole `axode run SCENE --trials 1` (pre-roll, physics, trackers, load cells, pipeline;
    process start-up included), as (scene seconds per wall second, per CPU second) of the
    scene's own clock (free-motion: 7 s, the 1.5 s pre-roll not counted)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        [str(binary), "run", scene, "--trials", "1"], cwd=REPO, check=True, capture_output=True
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return SCENE_SECONDS[scene] / wall, SCENE_SECONDS[scene] / cpu


# The scene clock of the scenes `--axode-trial` runs (their `duration_s`).
SCENE_SECONDS = {"free-motion": 7.0}


def span(xs: list[float]) -> str:
    return f"{min(xs):.1f}–{max(xs):.1f}" if len(xs) > 1 else f"{xs[0]:.1f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--dt-ms",
        type=float,
        nargs="+",
        default=[2.0, 5.0, 10.0],
        help="physics steps to run, ms (default 2 5 10)",
    )
    ap.add_argument(
        "--seconds",
        type=float,
        default=10.0,
        help="simulated seconds per run (default 10: the 5 s quintic and 5 s held)",
    )
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per case (min–max shown)")
    ap.add_argument("--servo", choices=["pi", "p"], default="pi")
    ap.add_argument(
        "--kp-factor",
        type=float,
        default=ACTUATOR_GAIN,
        help='servo "p": kp as a multiple of k_len = (EI/L)/r² (default 1.5)',
    )
    ap.add_argument(
        "--integrator", default="implicitfast", choices=["Euler", "implicit", "implicitfast", "RK4"]
    )
    ap.add_argument("--no-rod", action="store_true", help="free runs only")
    ap.add_argument(
        "--contact-timeconst-dt",
        type=float,
        default=2.0,
        help="the contacts' solref time constant in steps (default 2: the stiffest "
        "MuJoCo admits; its default 0.02 s is 10 steps at 2 ms)",
    )
    ap.add_argument(
        "--side-by-side",
        action="store_true",
        help="also run axode's sim_speed DT SECONDS (free) and print the ratio",
    )
    ap.add_argument(
        "--axode-bin",
        type=pathlib.Path,
        default=REPO / "target" / "release" / "examples" / "sim_speed",
        help="axode's sim_speed binary (cargo build --release --example sim_speed)",
    )
    ap.add_argument(
        "--axode-trial",
        type=pathlib.Path,
        metavar="AXODE",
        help="also time a whole `AXODE run free-motion --trials 1` (the axode binary, built "
        "with --no-default-features) in turn with MuJoCo's runs: issue 17's target",
    )
    ap.add_argument("--robot", type=pathlib.Path, default=ROBOT_FILE)
    ap.add_argument("--write-xml", type=pathlib.Path, help="write the free model's MJCF here")
    args = ap.parse_args()

    segments = load_robot(args.robot)
    print(
        f"MuJoCo {mujoco.__version__}, {args.robot.name}, servo {args.servo}, "
        f"integrator {args.integrator}, {args.seconds:g} s of the paper's quintic, "
        f"{args.repeat} timed runs per case (RTF min–max)"
    )
    cases = ["free"] if args.no_rod else ["free", "rod"]
    for dt_ms in args.dt_ms:
        dt = dt_ms * 1e-3
        table = command_table(segments, dt, args.seconds)
        models, notes = {}, []
        for case in cases:
            xml = mjcf(
                segments,
                dt,
                args.servo,
                args.kp_factor,
                case == "rod",
                args.integrator,
                args.contact_timeconst_dt * dt,
            )
            if args.write_xml and case == "free":
                args.write_xml.write_text(xml)
            models[case] = mujoco.MjModel.from_xml_string(xml)
            notes.append(f"  {case}: " + describe(checked_run(models[case], table, segments)))
        # The engines take turns, so that a shared machine's load falls on both alike.
        rtf = {case: [] for case in cases}
        axode, trial = [], []
        for _ in range(args.repeat):
            for case in cases:
                rtf[case].append(args.seconds / timed_run(models[case], table))
            if args.side_by_side:
                axode.append(axode_rtf(args.axode_bin, dt, args.seconds))
            if args.axode_trial:
                trial.append(axode_trial_rtf(args.axode_trial, "free-motion"))
        line = f"dt {dt_ms:g} ms: MuJoCo " + ", ".join(f"{c} {span(rtf[c])}x" for c in cases)
        if args.side_by_side:
            ratio = float(np.median(rtf["free"]) / np.median(axode))
            line += f" | axode free {span(axode)}x | MuJoCo/axode free (medians) {ratio:.1f}"
        if args.axode_trial:
            wall, cpu = [w for w, _ in trial], [c for _, c in trial]
            ratio = float(np.median(wall) / np.median(rtf["free"]))
            line += (
                f" | axode whole free-motion trial {span(wall)}x wall, {span(cpu)}x CPU"
                f" | trial/MuJoCo free (medians, wall) {ratio:.2f}"
            )
        print(line, *notes, sep="\n", flush=True)


def describe(check: dict) -> str:
    """One line on a checked run: stability, peaks, tip, and the rod's contact if any."""
    if not check["stable"]:
        text = f"UNSTABLE ({check['why']})"
    else:
        text = (
            f"stable (peak {check['peak_v']:.3g} m/s, {check['peak_w']:.3g} rad/s), tip "
            f"{check['tip_err_mm']:.2f} mm from the model's at the final psi"
        )
    if check["first_contact_s"] is not None:
        text += (
            f"; rod touched from {check['first_contact_s']:.3f} s for "
            f"{check['contact_s']:.2f} s, at most {1e3 * check['depth_m']:.3f} mm deep"
        )
    return text


if __name__ == "__main__":
    main()
