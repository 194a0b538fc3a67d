# Copyright 2026 boom_planner maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Hydraulic drive of the boom: cylinder geometry, flows, valve currents, flow-limited timing.

Jin & Wu (2013), Section 6, describe the controller that executes a planned configuration: "the
displacement increment of each cylinder is acquired by the geometrical relationship between the
cylinder and two adjacent arms.  Accordingly, the variation of hydraulic oil volume of each arm
cylinder is obtained.  And the driver current value is calculated by the proportion of variation of
the oil volume to the current increment."  This module is that chain, ROS-free and vectorised:
joint angle -> cylinder length (mounting geometry) -> oil volume / flow -> proportional-valve
current, and back (current -> flow -> rod speed -> length -> joint angle) for a simulated boom.

Joints and frames
    Cylinder ``i`` (``cylinder_1 .. cylinder_n``) drives arm joint ``i``, i.e. ``q[i]`` of
    ``q = [slew, theta_2, .., theta_{n+1}]`` (:mod:`boom_planner.kinematics`).  The slew is a
    hydraulic motor and only has a rate limit.  Each cylinder's pins are given in polar
    coordinates (radius, angle) about its joint, in a frame whose x-axis is the *proximal
    reference*: the horizontal for arm 1 (cylinder between the turret and arm 1) and, for the
    other joints, the direction from the joint back along the previous arm.  With Table 1's
    conventions the distal arm then lies at angle ``theta`` in this frame (``theta = 0``: folded
    back onto the previous arm, ``pi``: straight on), so a pin fixed on the distal arm at
    (r, beta) sits at angle ``theta + beta``.

Mounting geometries
    ``triangle``: cylinder between a pin A on the proximal body and a pin B on the distal arm;
    ``L^2 = a^2 + b^2 - 2 a b cos(theta + beta - alpha)`` (law of cosines), inverted in closed
    form.
    It is strictly monotone only while ``theta + beta - alpha`` stays inside (0, pi), so it cannot
    drive a range of 180 deg or more with a usable lever arm.
    ``four_bar``: the deflection linkage of real booms.  The cylinder runs from a base pin C on the
    previous arm to a moving pin P that joins a rocker (pivot H on the previous arm, length r) and
    a connecting link (length l) to a pin D on the driven arm.  P is the intersection of the
    circles (H, r) and (D, l) on the configured branch (+1: P to the left of the line H->D).
    ``theta(L)`` is inverted by Newton's method safeguarded by bisection, to 1e-12 rad.

    ``dL/dtheta`` is exact (analytic) for both; it is also the effective lever arm of the cylinder
    force about the joint (virtual work: torque = force * dL/dtheta).

Load-time checks (:class:`~boom_planner.config.ConfigError` naming the key and the joint)
    On a 0.05 deg grid over each joint's full range: the linkage assembles everywhere; ``L`` is
    strictly monotone with ``|dL/dtheta| >= hydraulics.min_lever_arm_m`` (a cylinder with no lever
    arm cannot hold the arm); the cylinder's ``[min_length_m, max_length_m]`` covers the lengths
    the range needs; the stroke fits in the body (``max - min <= min - dead_length``); rod < bore.

Modelling assumptions
    * Pressure-compensated (load-sensing) proportional valves: flow depends on the spool current
      only, not on the load.  Leakage and oil compressibility are neglected, so rod speed = flow /
      area, with the piston area when extending and the annulus area when retracting (the
      metered inflow; the outflow of the other chamber returns to tank).
    * Valve: deadband ``|I| <= deadband`` gives no flow; above it flow rises linearly to the
      section's rated flow at the maximum current and saturates there; the sign of the current is
      the direction (+ extends).  When the valves together ask for more than the pump delivers the
      flows are scaled down in proportion (flow sharing, as LUDV-type boom valves do).
    * Rod speed is limited per cylinder (``max_rod_speed_m_s`` and the valve's rated flow) and all
      cylinders share the boom pump flow; the slew motor is on its own circuit (rate limit only).
    * Acceleration: the valve amplifier ramps the current, so the flow of a section changes at
      most by its rated flow per ``valve_ramp_time_s``; the joint acceleration limit is that rod
      acceleration over the lever arm (the ``d2L/dtheta2 * thetadot^2`` term, tiny at boom
      speeds, is neglected).
    * Hydraulic work is nominal working pressure x oil volume supplied, not a load-dependent
      pressure (a first estimate of the pump's energy, also on lowering where the load overruns).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from .schema import ConfigError, Parameter

if TYPE_CHECKING:
    from .config import BoomGeometry

#: Mounting geometries a cylinder can have.
MOUNT_TYPES = ("triangle", "four_bar")
_CHECK_STEP = np.deg2rad(0.05)     # grid of the load-time checks (rad)
_LENGTH_TOL = 1e-9                 # m, slack of the cylinder-range check
_NEWTON_TOL = 1e-12                # rad, convergence of theta(L)
_NEWTON_MAX_ITER = 100
_L_MIN_PER_M3_S = 60_000.0         # 1 m^3/s = 60 000 L/min


def _arr(name: str, description: str, low: float, high: float) -> Parameter:
    return Parameter(f"hydraulics.{name}", "float[]", description, low=low, high=high,
                     length="arms")


def _num(name: str, description: str, low: float, high: float) -> Parameter:
    return Parameter(f"hydraulics.{name}", "float", description, low=low, high=high)


#: The ``hydraulics.*`` parameters; per-cylinder arrays are ordered cylinder_1 .. cylinder_n.
HYDRAULICS_PARAMETERS: tuple[Parameter, ...] = (
    Parameter("hydraulics.four_bar_joints", "str[]", "Arm joints driven through a four-bar "
              "linkage (names from boom.joint_names); every other arm joint has a triangle "
              "mount", required=False, default=()),
    _arr("bore_m", "Cylinder bore (piston diameter) (m)", 0.01, 1.0),
    _arr("rod_m", "Cylinder rod diameter (m)", 0.005, 1.0),
    _arr("min_length_m", "Cylinder length fully retracted, pin to pin (m)", 0.05, 20.0),
    _arr("max_length_m", "Cylinder length fully extended, pin to pin (m)", 0.05, 40.0),
    _arr("dead_length_m", "Retracted length not available for stroke: piston, gland, eyes (m)",
         0.0, 10.0),
    _arr("base_pin_radius_m", "Cylinder base pin on the proximal body: distance from the joint "
         "(m)", 0.0, 20.0),
    _arr("base_pin_angle_deg", "Cylinder base pin: angle from the proximal reference (deg)",
         -360.0, 360.0),
    _arr("arm_pin_radius_m", "Pin on the driven arm (rod eye or link pin): distance from the "
         "joint (m)", 0.01, 20.0),
    _arr("arm_pin_angle_deg", "Pin on the driven arm: angle from the arm's axis (deg)",
         -360.0, 360.0),
    _arr("rocker_pivot_radius_m", "Four-bar: rocker pivot on the proximal arm, distance from the "
         "joint (m; unused for triangle mounts)", 0.0, 20.0),
    _arr("rocker_pivot_angle_deg", "Four-bar: rocker pivot angle from the proximal reference "
         "(deg)", -360.0, 360.0),
    _arr("rocker_length_m", "Four-bar: rocker length, pivot to the cylinder rod eye (m)",
         0.0, 20.0),
    _arr("link_length_m", "Four-bar: connecting link length, rod eye to the arm pin (m)",
         0.0, 20.0),
    _arr("linkage_branch", "Four-bar assembly branch: +1 rod eye left of pivot->arm pin, -1 "
         "right (0 for triangle mounts)", -1.0, 1.0),
    _arr("max_rod_speed_m_s", "Maximum rod speed of the cylinder (m/s)", 1e-3, 2.0),
    _arr("valve_max_flow_l_min", "Rated flow of the cylinder's valve section at full current "
         "(L/min)", 0.1, 2000.0),
    _num("pump_flow_l_min", "Pump flow available to the boom cylinders together (L/min)",
         0.1, 5000.0),
    _num("valve_deadband_mA", "Valve current below which the spool passes no flow (mA)",
         0.0, 5000.0),
    _num("valve_max_current_mA", "Valve current of the rated flow (saturation) (mA)",
         1.0, 5000.0),
    _num("valve_ramp_time_s", "Amplifier ramp: time from zero to rated flow (s)", 0.01, 20.0),
    _num("slew_max_rate_deg_s", "Maximum slew rate of the slewing gear (deg/s)", 0.01, 90.0),
    _num("nominal_pressure_bar", "Nominal working pressure for the hydraulic work estimate "
         "(bar)", 1.0, 700.0),
    _num("min_lever_arm_m", "Smallest |dL/dtheta| accepted over a joint's range (m/rad)",
         1e-4, 10.0),
)


@dataclass(frozen=True)
class CylinderTrajectory:
    """The cylinders' side of a joint trajectory (K samples, n cylinders).

    ``stroke`` is the rod extension from fully retracted (``length - min_length``); ``flow`` is the
    metered inflow, + extending (piston side) / - retracting (annulus side); ``valve_current`` has
    the sign of the direction.  ``oil_volume_l`` is the oil each cylinder takes in over the whole
    trajectory (area(direction) x |dL| between samples), ``total_oil_volume_l`` their sum.
    """

    t: np.ndarray                 # (K,) s
    length: np.ndarray            # (K, n) m, pin to pin
    stroke: np.ndarray            # (K, n) m
    rod_speed: np.ndarray         # (K, n) m/s
    flow: np.ndarray              # (K, n) L/min, signed
    valve_current: np.ndarray     # (K, n) mA, signed
    oil_volume_l: np.ndarray      # (n,) L
    total_oil_volume_l: float     # L


def _polar(radius: np.ndarray, angle: np.ndarray) -> np.ndarray:
    return np.stack((radius * np.cos(angle), radius * np.sin(angle)), axis=-1)


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


class HydraulicsModel:
    """Cylinders, valves and pump of a boom (see the module docstring for the assumptions).

    Geometry methods take the arm-joint angles ``theta`` = ``q[..., 1:]`` (radians, ``(..., n)``);
    timing and energy methods take full joint vectors ``q`` (``(..., n + 1)``).  Lengths are in m,
    flows in L/min, currents in mA, volumes in litres.
    """

    def __init__(self, boom: BoomGeometry, p: Mapping[str, Any]) -> None:
        n = boom.n_arms
        self.n_cylinders = n
        self.joint_names = tuple(boom.joint_names[1:])
        self.theta_min = np.asarray(boom.joint_min[1:], dtype=float)
        self.theta_max = np.asarray(boom.joint_max[1:], dtype=float)
        self._slew_min = float(boom.joint_min[0])
        self._slew_max = float(boom.joint_max[0])

        def get(name: str) -> np.ndarray:
            return np.asarray(p[f"hydraulics.{name}"], dtype=float)

        four_bar = tuple(p.get("hydraulics.four_bar_joints") or ())
        for name in four_bar:
            if name not in self.joint_names:
                raise ConfigError("hydraulics.four_bar_joints", f"{name!r} is not an arm joint "
                                  f"of boom.joint_names ({', '.join(self.joint_names)})")
        self.mount_type = tuple("four_bar" if j in four_bar else "triangle"
                                for j in self.joint_names)
        self._fb = np.array([m == "four_bar" for m in self.mount_type])
        self._tri = ~self._fb

        self.bore = get("bore_m")
        self.rod = get("rod_m")
        self.min_length = get("min_length_m")
        self.max_length = get("max_length_m")
        self.dead_length = get("dead_length_m")
        self.piston_area = np.pi / 4.0 * self.bore ** 2
        self.annulus_area = np.pi / 4.0 * (self.bore ** 2 - self.rod ** 2)
        self._base = _polar(get("base_pin_radius_m"), np.deg2rad(get("base_pin_angle_deg")))
        self._arm_r = get("arm_pin_radius_m")
        self._arm_a = np.deg2rad(get("arm_pin_angle_deg"))
        self._pivot = _polar(get("rocker_pivot_radius_m"),
                             np.deg2rad(get("rocker_pivot_angle_deg")))
        self._rocker = get("rocker_length_m")
        self._link = get("link_length_m")
        self._branch = get("linkage_branch")
        self.max_rod_speed = get("max_rod_speed_m_s")
        self.valve_max_flow = get("valve_max_flow_l_min")
        self.pump_flow = float(p["hydraulics.pump_flow_l_min"])
        self.valve_deadband = float(p["hydraulics.valve_deadband_mA"])
        self.valve_max_current = float(p["hydraulics.valve_max_current_mA"])
        self.valve_ramp_time = float(p["hydraulics.valve_ramp_time_s"])
        self.slew_max_rate = np.deg2rad(float(p["hydraulics.slew_max_rate_deg_s"]))
        self.nominal_pressure = float(p["hydraulics.nominal_pressure_bar"]) * 1e5   # Pa
        self.min_lever_arm = float(p["hydraulics.min_lever_arm_m"])
        self._check_parameters()
        self._check_ranges()
        # Rod speed limits by direction: the cylinder's own and the valve's rated flow / area.
        q_valve = self.valve_max_flow / _L_MIN_PER_M3_S
        self.max_extend_speed = np.minimum(self.max_rod_speed, q_valve / self.piston_area)
        self.max_retract_speed = np.minimum(self.max_rod_speed, q_valve / self.annulus_area)

    # ------------------------------------------------------------------ load-time checks
    def _key(self, name: str, i: int) -> str:
        return f"hydraulics.{name}[{i}]"

    def _who(self, i: int) -> str:
        return f"cylinder_{i + 1} ({self.joint_names[i]}, {self.mount_type[i]})"

    def _check_parameters(self) -> None:
        for i in range(self.n_cylinders):
            if self.rod[i] >= self.bore[i]:
                raise ConfigError(self._key("rod_m", i), f"{self._who(i)}: rod {self.rod[i]:g} m "
                                  f"is not thinner than the bore {self.bore[i]:g} m")
            stroke = self.max_length[i] - self.min_length[i]
            if stroke <= 0.0:
                raise ConfigError(self._key("max_length_m", i), f"{self._who(i)}: max length "
                                  f"{self.max_length[i]:g} m is not above the min length "
                                  f"{self.min_length[i]:g} m")
            if stroke > self.min_length[i] - self.dead_length[i]:
                raise ConfigError(self._key("max_length_m", i), f"{self._who(i)}: stroke "
                                  f"{stroke:.3f} m does not fit in the retracted length "
                                  f"{self.min_length[i]:g} m minus the dead length "
                                  f"{self.dead_length[i]:g} m")
            if self._fb[i]:
                for name, value in (("rocker_length_m", self._rocker[i]),
                                    ("link_length_m", self._link[i])):
                    if value <= 0.0:
                        raise ConfigError(self._key(name, i), f"{self._who(i)} needs a positive "
                                          f"{name}")
                if abs(self._branch[i]) != 1.0:
                    raise ConfigError(self._key("linkage_branch", i), f"{self._who(i)}: branch "
                                      f"must be +1.0 or -1.0, got {self._branch[i]:g}")
        if self.valve_max_current <= self.valve_deadband:
            raise ConfigError("hydraulics.valve_max_current_mA", "must be above "
                              "hydraulics.valve_deadband_mA")

    def _check_ranges(self) -> None:
        """Assembly, strict monotonicity / lever arm and cylinder reach over every joint range."""
        span = self.theta_max - self.theta_min
        steps = int(np.ceil(span.max() / _CHECK_STEP))
        grid = self.theta_min + span * np.linspace(0.0, 1.0, steps + 1)[:, None]   # (S, n)
        length, lever, assembled = self._geometry(grid)
        for i in range(self.n_cylinders):
            deg = np.rad2deg(grid[:, i])
            if not assembled[:, i].all():
                bad = deg[~assembled[:, i]]
                raise ConfigError(self._key("link_length_m", i), f"{self._who(i)}: the linkage "
                                  f"cannot be assembled for {bad.min():.1f}..{bad.max():.1f} deg "
                                  f"of the joint range (check the rocker/link lengths and pins)")
            arm = lever[:, i] * np.sign(lever[0, i])
            if arm.min() < self.min_lever_arm:
                j = int(np.argmin(arm))
                what = "L(theta) is not strictly monotone" if arm[j] <= 0.0 else \
                    f"the lever arm |dL/dtheta| falls to {arm[j]:.4f} m"
                raise ConfigError(self._key("arm_pin_angle_deg", i), f"{self._who(i)}: {what} "
                                  f"at {deg[j]:.1f} deg (needs >= hydraulics.min_lever_arm_m = "
                                  f"{self.min_lever_arm:g} m over "
                                  f"{deg[0]:g}..{deg[-1]:g} deg)")
            need_lo, need_hi = length[:, i].min(), length[:, i].max()
            if need_lo < self.min_length[i] - _LENGTH_TOL:
                raise ConfigError(self._key("min_length_m", i), f"{self._who(i)}: the joint range "
                                  f"needs {need_lo:.4f} m, below the retracted length "
                                  f"{self.min_length[i]:g} m")
            if need_hi > self.max_length[i] + _LENGTH_TOL:
                raise ConfigError(self._key("max_length_m", i), f"{self._who(i)}: the joint range "
                                  f"needs {need_hi:.4f} m, beyond the extended length "
                                  f"{self.max_length[i]:g} m")
        ends = np.stack((self.theta_min, self.theta_max))
        end_lengths = self.cylinder_lengths(ends)
        self.length_at_min_joint = end_lengths[0]
        self.length_at_max_joint = end_lengths[1]
        self.extends_with_angle = lever[0] > 0.0
        self.joint_length_min = end_lengths.min(axis=0)
        self.joint_length_max = end_lengths.max(axis=0)

    # ------------------------------------------------------------------ geometry
    def _geometry(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(L, dL/dtheta, assembled) for arm-joint angles ``theta`` (..., n)."""
        theta = np.asarray(theta, dtype=float)
        arm_angle = theta + self._arm_a
        pin = _polar(self._arm_r, arm_angle)                                # (..., n, 2)
        dpin = _polar(self._arm_r, arm_angle + np.pi / 2.0)                 # d pin / d theta
        assembled = np.ones(theta.shape, dtype=bool)
        moving, dmoving = pin, dpin                                         # triangle: rod eye
        if self._fb.any():
            fb = self._fb
            e = pin[..., fb, :] - self._pivot[fb]
            de = dpin[..., fb, :]
            rho2 = np.einsum("...k,...k->...", e, e)
            rho = np.sqrt(rho2)
            r, link = self._rocker[fb], self._link[fb]
            cos_k = (r ** 2 + rho2 - link ** 2) / (2.0 * r * rho)
            assembled[..., fb] = np.abs(cos_k) < 1.0
            cos_k = np.clip(cos_k, -1.0, 1.0)
            sin_k = np.sqrt(1.0 - cos_k ** 2)
            drho = np.einsum("...k,...k->...", e, de) / rho
            dcos_k = (rho2 - r ** 2 + link ** 2) / (2.0 * r * rho2) * drho
            with np.errstate(divide="ignore", invalid="ignore"):
                dk = -dcos_k / sin_k
            psi = np.arctan2(e[..., 1], e[..., 0]) + self._branch[fb] * np.arccos(cos_k)
            dpsi = _cross(e, de) / rho2 + self._branch[fb] * dk
            moving = moving.copy()
            dmoving = dmoving.copy()
            moving[..., fb, :] = self._pivot[fb] + _polar(r, psi)
            dmoving[..., fb, :] = _polar(r, psi + np.pi / 2.0) * dpsi[..., None]
        rel = moving - self._base
        length = np.hypot(rel[..., 0], rel[..., 1])
        lever = np.einsum("...k,...k->...", rel, dmoving) / length
        return length, lever, assembled

    def cylinder_lengths(self, theta: np.ndarray) -> np.ndarray:
        """L(theta): pin-to-pin length of every cylinder (m), ``theta`` (..., n) rad."""
        return self._geometry(theta)[0]

    def length_derivative(self, theta: np.ndarray) -> np.ndarray:
        """dL/dtheta (m/rad), exact; also the cylinder's lever arm about its joint."""
        return self._geometry(theta)[1]

    def joint_angles_from_lengths(self, lengths: np.ndarray) -> np.ndarray:
        """theta(L) (rad), ``lengths`` (..., n) m, clamped to the lengths of the joint range.

        The joint's end stops come before the cylinder's (its range lies inside
        ``[min_length, max_length]``), so a length beyond them gives the end-stop angle.
        Triangle mounts are inverted in closed form, four-bar ones by safeguarded Newton.
        """
        lengths = np.clip(np.asarray(lengths, dtype=float), self.joint_length_min,
                          self.joint_length_max)
        theta = np.empty(lengths.shape)
        tri = self._tri
        if tri.any():
            a = np.hypot(self._base[tri, 0], self._base[tri, 1])
            b = self._arm_r[tri]
            cos_g = np.clip((a ** 2 + b ** 2 - lengths[..., tri] ** 2) / (2.0 * a * b), -1.0, 1.0)
            offset = self._arm_a[tri] - np.arctan2(self._base[tri, 1], self._base[tri, 0])
            gamma_lo = np.angle(np.exp(1j * (self.theta_min[tri] + offset)))   # in (-pi, pi]
            gamma = np.sign(gamma_lo) * np.arccos(cos_g)
            theta[..., tri] = self.theta_min[tri] + gamma - gamma_lo
        if self._fb.any():
            theta[..., self._fb] = self._invert_four_bar(lengths)
        return np.clip(theta, self.theta_min, self.theta_max)

    def _invert_four_bar(self, lengths: np.ndarray) -> np.ndarray:
        """Newton on the monotone L(theta) of the four-bar joints, kept in a bisection bracket."""
        fb = self._fb
        target = lengths[..., fb]
        sense = np.where(self.extends_with_angle[fb], 1.0, -1.0)
        lo = np.broadcast_to(self.theta_min[fb], target.shape).copy()
        hi = np.broadcast_to(self.theta_max[fb], target.shape).copy()
        l_lo, l_hi = self.length_at_min_joint[fb], self.length_at_max_joint[fb]
        x = lo + (hi - lo) * (target - l_lo) / (l_hi - l_lo)
        full = np.empty(target.shape[:-1] + (self.n_cylinders,))
        full[...] = 0.5 * (self.theta_min + self.theta_max)
        for _ in range(_NEWTON_MAX_ITER):
            full[..., fb] = x
            length, lever, _ = self._geometry(full)
            f = sense * (length[..., fb] - target)          # increasing in theta
            slope = sense * lever[..., fb]                   # > min_lever_arm by the load check
            hi = np.where(f > 0.0, x, hi)
            lo = np.where(f <= 0.0, x, lo)
            step = np.where(f == 0.0, x, x - f / slope)
            x_new = np.where((step > lo) & (step < hi) | (f == 0.0), step, 0.5 * (lo + hi))
            done = np.abs(x_new - x) <= _NEWTON_TOL
            x = x_new
            if done.all():
                break
        return x

    # ------------------------------------------------------------------ flows and valves
    def area(self, direction: np.ndarray) -> np.ndarray:
        """Oil-side area (m^2): piston when ``direction`` > 0 (extend), annulus otherwise."""
        return np.where(np.asarray(direction) > 0.0, self.piston_area, self.annulus_area)

    def rod_speed_to_flow(self, rod_speed: np.ndarray) -> np.ndarray:
        """Signed metered inflow (L/min) for signed rod speeds (m/s), ``(..., n)``."""
        rod_speed = np.asarray(rod_speed, dtype=float)
        return self.area(rod_speed) * rod_speed * _L_MIN_PER_M3_S

    def flow_to_rod_speed(self, flow: np.ndarray,
                          direction: np.ndarray | None = None) -> np.ndarray:
        """Rod speed (m/s, + extending) of a flow (L/min) into the side set by ``direction``.

        ``direction`` (+1 extend / -1 retract, per cylinder) defaults to the sign of ``flow``.
        """
        flow = np.asarray(flow, dtype=float)
        sign = np.sign(flow) if direction is None else np.sign(np.asarray(direction, float))
        return sign * np.abs(flow) / _L_MIN_PER_M3_S / self.area(sign)

    def flow_to_valve_current(self, flow: np.ndarray) -> np.ndarray:
        """Valve current (mA, sign = direction) that meters ``flow`` (L/min), saturated.

        Zero flow is the centred spool (0 mA); any other flow needs the deadband plus the gain
        ``(I_max - I_deadband) / Q_rated`` per L/min, capped at ``I_max``.
        """
        flow = np.asarray(flow, dtype=float)
        gain = (self.valve_max_current - self.valve_deadband) / self.valve_max_flow
        magnitude = np.minimum(self.valve_deadband + gain * np.abs(flow), self.valve_max_current)
        return np.where(flow == 0.0, 0.0, np.sign(flow) * magnitude)

    def valve_current_to_flow(self, current_mA: np.ndarray) -> np.ndarray:
        """Signed flow (L/min) the valves pass at ``current_mA`` (..., n), with the pump's share.

        Inside the deadband: 0; above: linear up to the rated flow at ``valve_max_current_mA``,
        then saturated.  If the valves together ask for more than ``pump_flow_l_min`` every flow
        is scaled by the same factor (flow sharing).
        """
        current = np.asarray(current_mA, dtype=float)
        opening = np.clip((np.abs(current) - self.valve_deadband)
                          / (self.valve_max_current - self.valve_deadband), 0.0, 1.0)
        flow = np.sign(current) * opening * self.valve_max_flow
        demand = np.abs(flow).sum(axis=-1, keepdims=True)
        share = np.minimum(1.0, self.pump_flow / np.maximum(demand, 1e-300))
        return flow * share

    # ------------------------------------------------------------------ trajectories
    def cylinder_trajectory(self, t: np.ndarray, q: np.ndarray,
                            qd: np.ndarray) -> CylinderTrajectory:
        """Cylinder lengths, rod speeds, flows, valve currents and oil of a joint trajectory.

        ``t`` (K,) s, ``q`` (K, n+1) rad, ``qd`` (K, n+1) rad/s.  Rod speed = dL/dtheta * thetadot
        (Section 6: "displacement increment of each cylinder ... variation of hydraulic oil
        volume ... driver current"); the oil volume counts each sample interval's |dL| with the
        area of its direction.
        """
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        length, lever, _ = self._geometry(q[:, 1:])
        rod_speed = lever * qd[:, 1:]
        flow = self.rod_speed_to_flow(rod_speed)
        step = np.diff(length, axis=0)
        oil = (self.area(step) * np.abs(step)).sum(axis=0) * 1000.0
        return CylinderTrajectory(t=t, length=length, stroke=length - self.min_length,
                                  rod_speed=rod_speed, flow=flow,
                                  valve_current=self.flow_to_valve_current(flow),
                                  oil_volume_l=oil, total_oil_volume_l=float(oil.sum()))

    def max_path_rate(self, q_samples: np.ndarray, dq_ds: np.ndarray) -> float:
        """Largest ds/dt with every sample within the rod-speed, pump-flow and slew limits.

        ``q_samples`` (K, n+1) rad on a path q(s), ``dq_ds`` (K, n+1) its derivative.  At rate
        ``sdot``: rod speed ``|dL/dtheta * dtheta/ds| * sdot`` <= the cylinder's limit in that
        direction, the sum of the cylinders' inflows <= the pump flow, ``|dslew/ds| * sdot`` <= the
        slew rate.  ``inf`` if nothing moves.
        """
        q_samples = np.asarray(q_samples, dtype=float)
        if not q_samples.size:
            return float("inf")
        lever = self.length_derivative(q_samples[:, 1:])
        return float(self._path_rates(lever[None], np.asarray(dq_ds, dtype=float)[None])[0])

    def segment_limits(self, q_samples: np.ndarray, dq_ds: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
        """For a batch of paths ``q_samples`` (S, K, n+1) with derivatives ``dq_ds``: each
        path's :meth:`max_path_rate` (S,) and the :meth:`joint_acceleration_limits` at its
        samples (S, K, n+1), from one cylinder-geometry evaluation (the timing of a motion's
        segments, :func:`.trajectory.time_parameterise`, asked both of each segment in turn:
        ~0.75 ms a segment, 2-4 ms a plan)."""
        q_samples = np.asarray(q_samples, dtype=float)
        lever = self.length_derivative(q_samples[..., 1:])
        return (self._path_rates(lever, np.asarray(dq_ds, dtype=float)),
                self._acceleration_limits(lever))

    def _path_rates(self, lever: np.ndarray, dq_ds: np.ndarray) -> np.ndarray:
        """:meth:`max_path_rate` of paths (S, K, n+1) from their cylinders' ``lever``
        (dL/dtheta, (S, K, n)), (S,)."""
        dl_ds = lever * dq_ds[..., 1:]
        speed_per_rate = np.abs(dl_ds)
        limit = np.where(dl_ds > 0.0, self.max_extend_speed, self.max_retract_speed)
        flow_per_rate = (self.area(dl_ds) * speed_per_rate).sum(axis=-1) * _L_MIN_PER_M3_S
        with np.errstate(divide="ignore"):
            rod = (limit / speed_per_rate).min(axis=(1, 2), initial=np.inf)
            pump = (self.pump_flow / flow_per_rate).min(axis=1, initial=np.inf)
            slew = (self.slew_max_rate / np.abs(dq_ds[..., 0])).min(axis=1, initial=np.inf)
        return np.minimum(np.minimum(rod, pump), slew)

    def joint_velocity_limits(self, q: np.ndarray) -> np.ndarray:
        """Speed limit of each joint moving alone at ``q`` (..., n+1): rad/s, (..., n+1).

        A cylinder alone gets the whole pump flow; its limit is the smaller of rod-speed limit and
        pump flow / area, over the lever arm, taking the slower direction (extend / retract).
        """
        lever = np.abs(self.length_derivative(np.asarray(q, dtype=float)[..., 1:]))
        pump = self.pump_flow / _L_MIN_PER_M3_S
        rod = np.minimum(np.minimum(self.max_extend_speed, pump / self.piston_area),
                         np.minimum(self.max_retract_speed, pump / self.annulus_area))
        arms = rod / lever
        slew = np.full(arms.shape[:-1] + (1,), self.slew_max_rate)
        return np.concatenate((slew, arms), axis=-1)

    def joint_acceleration_limits(self, q: np.ndarray) -> np.ndarray:
        """Acceleration limit of each joint at ``q`` (..., n+1): rad/s^2, (..., n+1).

        The amplifier ramps a valve from zero to rated flow in ``valve_ramp_time_s``, so a rod
        accelerates by at most (rated flow / area) per ramp time (the slower direction), and the
        joint by that over the lever arm; the slew reaches its rate in the same ramp time.
        """
        return self._acceleration_limits(
            self.length_derivative(np.asarray(q, dtype=float)[..., 1:]))

    def _acceleration_limits(self, lever: np.ndarray) -> np.ndarray:
        """:meth:`joint_acceleration_limits` from the cylinders' ``lever`` (dL/dtheta)."""
        q_valve = self.valve_max_flow / _L_MIN_PER_M3_S
        rod_acc = q_valve / np.maximum(self.piston_area, self.annulus_area) / self.valve_ramp_time
        arms = rod_acc / np.abs(lever)
        slew = np.full(arms.shape[:-1] + (1,), self.slew_max_rate / self.valve_ramp_time)
        return np.concatenate((slew, arms), axis=-1)

    # ------------------------------------------------------------------ energy
    def oil_volume_between(self, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        """Oil (L) the cylinders take in to go from ``q_from`` (n+1,) to each ``q_to`` (N, n+1).

        sum_i area_i(direction) * |L_i(to) - L_i(from)|; exact for any path along which each
        joint moves monotonically (L is monotone in its joint angle), e.g. a straight line in
        joint space.  The slew motor's oil is not counted.
        """
        start = self.cylinder_lengths(np.asarray(q_from, dtype=float)[..., 1:])
        delta = self.cylinder_lengths(np.asarray(q_to, dtype=float)[..., 1:]) - start
        return (self.area(delta) * np.abs(delta)).sum(axis=-1) * 1000.0

    def hydraulic_work(self, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        """Hydraulic work estimate (J): nominal working pressure x oil volume supplied.

        Not load dependent: it neither credits the load's help on lowering nor models the
        counterbalance valves' throttling.
        """
        return self.nominal_pressure * self.oil_volume_between(q_from, q_to) / 1000.0

    def __repr__(self) -> str:
        cylinders = ", ".join(
            f"{self.mount_type[i]} {self.bore[i] * 1e3:.0f}/{self.rod[i] * 1e3:.0f} mm "
            f"L {self.joint_length_min[i]:.3f}..{self.joint_length_max[i]:.3f} m"
            for i in range(self.n_cylinders))
        return (f"HydraulicsModel({self.n_cylinders} cylinders [{cylinders}], "
                f"pump {self.pump_flow:g} L/min, valves {self.valve_deadband:g}.."
                f"{self.valve_max_current:g} mA, slew {np.rad2deg(self.slew_max_rate):g} deg/s, "
                f"{self.nominal_pressure / 1e5:g} bar)")
