"""Linear stability of the vehicle on straight track: the eigen-analysis of its tangent.

The Exudyn vehicle-track system of :mod:`tcsim.model.assembly` at speed V, linearized
about its steady centred motion on a straight (the static equilibrium carried along at V, the
wheelsets rolling freely). The state is the perturbation of that motion, per rigid body the
global displacement dp, a small global rotation dtheta (R = exp(dtheta~) R_ref(t), R_ref the
steadily spinning reference), the velocity dv and the global angular velocity domega
(omega = omega_ref + domega), then the track masses' coordinates and velocities. Its
kinematics is exact to first order, dtheta' = domega + omega_ref x dtheta (the spin carries a
roll into a yaw rate and back: the wheelset's gyroscopic coupling); its dynamics are central
finite differences of the system's own right-hand side (Exudyn's ODE2 residual with the contact
user function, divided by the constant mass matrix of the rigid bodies and track masses). On a
straight the motion is invariant under translation along the track and under the wheelset's
spin angle (axisymmetric wheelsets, spring frames that do not spin), so this Jacobian is the
linear system of every instant. The wheelsets' spin angles are cyclic (no force depends on them)
and are left out of the state: their zero eigenvalues would only spoil the eigenvectors.
Eigenvalues: scipy.linalg.eig. (Exudyn's own ComputeLinearizedSystem does take the contact user
function in, but it differentiates in the system's coordinates about the instant's state, where
the spinning wheelsets' rotation vectors are no steady state; its ComputeODE2Eigenvalues gives
the real eigenvalues of the undamped M, K problem, which has no hunting.)

The wheel-rail contact (S1002 / 60E1) is nonlinear: this is the tangent at the centred state,
the contact geometry's slope at y = 0 (for the default 1435 mm set-up the equivalent conicity of
amplitudes below the contact-point jump at 0.2 mm, about 0.11). No linearization "at an
amplitude" is offered: the harmonic linearization of the wheelsets' lateral columns along the
rigid contact's path was tried, and the elastic multi-point contact's yaw moment along that path
is only 0.54 (0.5 mm) to 0.44 (2 mm) of what the rigid pair's equivalent conicity predicts (the
jump is smeared by the load sharing of the two contacts), so its frequencies missed Klingel's
with that conicity by 30-35 %. Amplitude-dependent behaviour is the nonlinear scan's.

The hunting mode is the least damped of the oscillatory modes below HUNTING_MAX_FREQUENCY in
which the wheelsets' lateral, roll and yaw motion has a share of at least WHEELSET_SHARE_MIN
(the wheelsets' in-phase and anti-phase kinematic modes and the car body's lateral modes they
drive; not the vertical, pitch and longitudinal modes, where that share is nil); the linear
critical speed is where its damping ratio crosses zero (linear interpolation between speeds).

Klingel's kinematic wheelset: f = V / (2 pi) sqrt(lambda / (r0 b0)), lambda the equivalent
conicity, r0 the rolling radius and b0 half the distance of the running circles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from tcsim.geometry import Route, standard_curve
from tcsim.model.assembly import VehicleTrackSystem, rotation_matrix

HUNTING_MAX_FREQUENCY = 15.0  # Hz: above lie the track masses on their springs and the Hertz modes
WHEELSET_SHARE_MIN = 0.05
STRAIGHT_LENGTH = 60.0        # m, the straight of the linearization's route
H_POSITION = 1e-7             # m and rad, finite-difference steps
H_VELOCITY = 1e-6             # m/s and rad/s


def straight_route(length):
    """A route whose first `length` metres are straight (the curve after it is never reached)."""
    return Route(standard_curve(degree=5, R=1200.0, H=0.075, l0=48.73), straight_length=length,
                 arc_length=10.0)


def free_wheelsets(vehicle):
    """The vehicle with its primary suspension free in the horizontal plane (longitudinal and
    lateral stiffness 1 N/m, no damping): its wheelsets run as free wheelsets under the car
    body's load, carried by the vertical springs."""
    k, c = vehicle.suspension_stiffness, vehicle.suspension_damping
    return replace(vehicle, suspension_stiffness=(1.0, 1.0, k[2]),
                   suspension_damping=(0.0, 0.0, c[2]))


def klingel_frequency(speed, conicity, rolling_radius, half_base):
    """Klingel's kinematic hunting frequency [Hz] of a free wheelset: speed [m/s], equivalent
    conicity [-], rolling radius r0 [m], half the running circles' distance b0 [m]."""
    return speed / (2 * math.pi) * math.sqrt(conicity / (rolling_radius * half_base))


@dataclass
class Mode:
    """One eigenvalue of the linearized system: eigenvalue [1/s], frequency [Hz], damping ratio
    [-], share of the wheelsets' lateral, roll and yaw motion in its eigenvector [-]."""

    eigenvalue: complex
    frequency: float
    damping_ratio: float
    wheelset_share: float


class Linearization:
    """The linear system of the vehicle on a straight at speed [m/s] (module docstring).

    vehicle, track: parameter objects. ``matrix`` is the state matrix A (x' = A x),
    ``labels`` name its states, ``half_base`` is b0 [m].
    """

    def __init__(self, vehicle, track, speed):
        self.speed = float(speed)
        system = self.system = VehicleTrackSystem(straight_route(STRAIGHT_LENGTH), vehicle,
                                                  track, speed, 0.5 * STRAIGHT_LENGTH)
        # the reference orientations are the identity up to the static equilibrium's small
        # rotations, which add to dtheta (errors of second order)
        self.offsets = range(0, system.track_base, 6)       # the rigid bodies' nodes
        rotations = [o + k for o in self.offsets for k in (3, 4, 5)]
        if np.max(np.abs(system.q0[rotations])) > 1e-6:
            raise RuntimeError("the linearization needs the bodies unrotated at the start")
        self.n = system.n
        # the reference angular velocities, global
        self.omega_ref = [rotation_matrix(system.q0[o + 3:o + 6]) @ system.v0[o + 3:o + 6]
                          for o in self.offsets]
        labels = _labels(system)
        spins = {f"ws{j + 1}_pitch" for j in range(system.wheelsets)}
        spins |= {f"track_y_int_{j + 1}" for j in range(system.wheelsets)}  # nothing sees them
        keep = [i for i, name in enumerate(labels) if name not in spins]
        self.labels = [labels[i] for i in keep]
        self.matrix = self._jacobian()[np.ix_(keep, keep)]
        self.half_base = system.contact.half_base
        # Exudyn keeps a system's memory until its container is reset
        system.SC.Reset()
        del self.system

    # -- right-hand side in perturbation coordinates -----------------------------------------
    def _rhs(self, x):
        """x' of the perturbation state x (2 n,)."""
        n, system = self.n, self.system
        dq, dv = x[:n], x[n:]
        q = system.q0 + dq
        v = system.v0 + dv
        rotations = []
        for k, o in enumerate(self.offsets):
            R = rotation_matrix(q[o + 3:o + 6])
            rotations.append(R)
            v[o + 3:o + 6] = R.T @ (self.omega_ref[k] + dv[o + 3:o + 6])  # local angular velocity
        a = system.accelerations(q, v)
        out = np.empty(2 * n)
        out[:n] = dv
        out[n:] = a
        for k, o in enumerate(self.offsets):
            out[o + 3:o + 6] = dv[o + 3:o + 6] + np.cross(self.omega_ref[k], dq[o + 3:o + 6])
            out[n + o + 3:n + o + 6] = rotations[k] @ a[o + 3:o + 6]
        return out

    def _jacobian(self):
        n = self.n
        steps = np.concatenate([np.full(n, H_POSITION), np.full(n, H_VELOCITY)])
        J = np.empty((2 * n, 2 * n))
        for j in range(2 * n):
            e = np.zeros(2 * n)
            e[j] = steps[j]
            J[:, j] = (self._rhs(e) - self._rhs(-e)) / (2 * steps[j])
        return J

    # -- modes -----------------------------------------------------------------------------------
    def modes(self):
        """Oscillatory modes (one of each conjugate pair), lowest frequency first."""
        values, vectors = scipy.linalg.eig(self.matrix)
        displacements = [i for i, name in enumerate(self.labels) if not name.endswith("_t")]
        lateral = np.array([self.labels[i].startswith("ws") and self.labels[i][4:] in
                            ("y", "roll", "yaw") for i in displacements])
        angle = np.array([self.labels[i].endswith(("roll", "pitch", "yaw"))
                          for i in displacements])
        # angles weighted by b0 to compare them with displacements in metres
        weight = np.where(angle, self.half_base, 1.0)
        out = []
        for lam, vec in zip(values, vectors.T):
            if lam.imag <= 1e-6:
                continue
            u2 = (np.abs(vec[displacements]) * weight) ** 2
            out.append(Mode(complex(lam), float(lam.imag / (2 * math.pi)),
                            float(-lam.real / abs(lam)), float(u2[lateral].sum() / u2.sum())))
        return sorted(out, key=lambda m: m.frequency)

    def hunting(self):
        """The hunting mode (module docstring)."""
        return hunting(self.modes())


def _labels(system):
    """Names of the system's coordinates (contact-object order) and then of their rates."""
    bodies = (["body"] + [f"ws{j + 1}" for j in range(system.wheelsets)]
              + [f"bogie{k + 1}" for k in range(system.bogies)])
    names = [f"{body}_{c}" for body in bodies for c in ("x", "y", "z", "roll", "pitch", "yaw")]
    if system.flexible:
        names += [f"{kind}_{j + 1}{side}" for j in range(system.wheelsets)
                  for kind, side in (("rail_z", "L"), ("rail_z", "R"), ("track_y", ""))]
    rates = [name + "_t" for name in names]
    if system.massless:     # the lateral elements: coordinates whose rates are displacements
        names += [f"track_y_int_{j + 1}" for j in range(system.wheelsets)]
        rates += [f"track_y_{j + 1}" for j in range(system.wheelsets)]
    return names + rates


def dopri5_step_limit(eigenvalues):
    """The largest step [s] at which DOPRI5 stays stable on every eigenvalue [1/s]: h |lambda|
    on each one's ray to the boundary |R(z)| = 1 of its stability polynomial (the 5th-order
    Taylor polynomial plus z^6 / 600), by bisection; inf if none has a negative real part."""
    def grows(z):
        return abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24 + z**5 / 120 + z**6 / 600) > 1.0
    limit = math.inf
    for lam in np.asarray(eigenvalues, dtype=complex):
        if not lam.real < 0.0:
            continue
        lo, hi = 0.0, 10.0 / abs(lam)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if grows(mid * lam) else (mid, hi)
        limit = min(limit, lo)
    return limit


def lateral_modes(modes):
    """The modes below HUNTING_MAX_FREQUENCY with a wheelset share of at least
    WHEELSET_SHARE_MIN (module docstring)."""
    return [m for m in modes
            if m.frequency < HUNTING_MAX_FREQUENCY and m.wheelset_share >= WHEELSET_SHARE_MIN]


def hunting(modes):
    """The hunting mode among the modes of one speed: the least damped lateral mode."""
    return min(lateral_modes(modes), key=lambda m: m.damping_ratio)


def linear_scan(vehicle, track, speeds):
    """The modes (:meth:`Linearization.modes`) at each speed [m/s]."""
    return [Linearization(vehicle, track, v).modes() for v in speeds]


def linear_critical_speed(speeds, damping_ratios):
    """Lowest speed [as given] at which the damping ratio crosses from > 0 to <= 0, linearly
    interpolated between neighbouring speeds (sorted here); None if it never does, the first
    speed if the motion is unstable there already."""
    order = np.argsort(speeds)
    v = np.asarray(speeds, dtype=float)[order]
    z = np.asarray(damping_ratios, dtype=float)[order]
    if z[0] <= 0:
        return float(v[0])
    for k in range(1, len(v)):
        if z[k] <= 0:
            return float(v[k - 1] + (v[k] - v[k - 1]) * z[k - 1] / (z[k - 1] - z[k]))
    return None
