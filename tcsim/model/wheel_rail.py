"""Wheel-rail forces of the whole vehicle for one state: the compiled hot path of the model.

One call of :func:`evaluate` per state computes, for both wheelsets and all four wheels,
kinematics in the route's 3-D track frame -> contact kernel (every local contact of a wheel with
its rail) -> Hertz normal force -> creepages -> fast creep forces -> forces and moments on the
wheelset and reactions on the travelling track masses, plus the constant-speed force on the car
body and (P_SUSPENSION) the primary suspension's forces. Exudyn calls it once per right-hand-side evaluation through a single ObjectGenericODE2
force user function spanning all nodes (assembly.py), so nothing has to be cached between user
functions.

Generalized coordinates q (and velocities q_t) in the order of that object's nodes:
    0:6    car body      (global displacement, rotation vector)   velocities: (v, local omega)
    6:12   wheelset 1 (leading), 12:18 wheelset 2: same
    18:24  track (flexible only): z1L, z1R, y1, z2L, z2R, y2: vertical rail displacements along
           the track normal b under each wheel and lateral track displacements along n [m]
The generalized forces are global forces and LOCAL torques (Exudyn's Lie-group rotation-vector
nodes), and forces on the track coordinates.

Contact frame of a wheel (Kalker's signs, docs/conventions.md): x along the track tangent t
(the rolling direction), z the contact normal pointing from the rail into the wheel, y = z x x.
Creepages are the wheel's slip against the rail over the wheelset's forward speed; spin
phi = (omega_wheel . z) / V [1/m]. Forces from the creep law act on the wheel; the rails get the reactions.

Per wheel side e = +1 (left, +n) or -1 (right). Profile coordinates (contact layer): lateral
positive towards the field side, z up; a contact angle gamma > 0 tilts the normal towards the
track centre (flange side).
"""

import math

import numpy as np

from tcsim.contact import gap
from tcsim.contact.creep import creep_forces
from tcsim.contact.hermite import hermite_weights, uniform_cell
from tcsim.contact.hertz import hertz_fast_from_penetration
from tcsim.jit import njit


# parameter vector (assembly.VehicleTrackSystem); the primary suspension's entries are used
# when P_SUSPENSION is 1 (see suspension())
(P_SPEED, P_S_START, P_KP, P_KD, P_R0, P_HALF_BASE, P_MU, P_G, P_NU, P_FLEXIBLE, P_SUSPENSION,
 P_SEMI_WHEELBASE, P_SPRING_HALF_SPACING, P_BODY_HEIGHT, P_SPRING_OFFSET) = range(15)
P_STIFFNESS = P_SPRING_OFFSET + 1    # kx, ky, kz [N/m]
P_DAMPING = P_STIFFNESS + 3           # dx, dy, dz [N s/m]
N_PARAMETERS = P_DAMPING + 3
MIN_CURVATURE_RATIO = 1e-3  # conformal contacts (B <= 0): B taken as this times A (Hertz fast
#                             path range); a non-Hertzian patch would need a multi-zone model

# diagnostics per wheel, rows 0..3 = 1L, 1R, 2L, 2R: Q and Y (as in simulate.py), creepages,
# contact angle and rolling radius of the most loaded contact, largest contact angle, number of
# contacts, lateral offset of the wheel from its rail [m], largest normal force [N]; the
# contact kernel's other inputs (dz [m], theta, psi [rad]; dy is D_DY) and the most loaded
# contact's Hertz semi-axes a, b [m] (benchmarks/simulation.py replays the kernels on them)
(D_Q, D_Y, D_XI, D_ETA, D_SPIN, D_GAMMA, D_GAMMA_MAX, D_CONTACTS, D_DY, D_RADIUS,
 D_N, D_DZ, D_THETA, D_PSI, D_A, D_B) = range(16)
N_DIAG = 16
WHEEL_NAMES = ("1L", "1R", "2L", "2R")
# row 4: arc length of the body [m], speed-holding force [N], arc lengths of the wheelsets [m]
N_DIAG_ROWS = 5


@njit
def rotation_vector_matrix(v0, v1, v2):
    """Rotation matrix of a rotation vector (Rodrigues), (3, 3)."""
    th2 = v0 * v0 + v1 * v1 + v2 * v2
    if th2 < 1e-16:
        s, c = 1.0 - th2 / 6.0, 0.5 - th2 / 24.0
    else:
        th = math.sqrt(th2)
        s, c = math.sin(th) / th, (1.0 - math.cos(th)) / th2
    A = np.empty((3, 3))
    A[0, 0] = 1.0 - c * (v1 * v1 + v2 * v2)
    A[1, 1] = 1.0 - c * (v0 * v0 + v2 * v2)
    A[2, 2] = 1.0 - c * (v0 * v0 + v1 * v1)
    A[0, 1] = -s * v2 + c * v0 * v1
    A[1, 0] = s * v2 + c * v0 * v1
    A[0, 2] = s * v1 + c * v0 * v2
    A[2, 0] = -s * v1 + c * v0 * v2
    A[1, 2] = -s * v0 + c * v1 * v2
    A[2, 1] = s * v0 + c * v1 * v2
    return A


@njit
def frame_at(ds, pos, dpos, rot, s, r, R):
    """Track frame at arc length s [m] from a table on the uniform grid 0, ds, 2 ds, ...:
    position r (3,) by cubic Hermite interpolation (C1, errors ~ds^4 k''), rotation R (3, 3)
    linear in s (errors ~(ds k)^2 / 8)."""
    i, u = uniform_cell(s / ds, pos.shape[0])
    h00, h10, h01, h11, _, _, _ = hermite_weights(u)
    for k in range(3):
        r[k] = h00 * pos[i, k] + h01 * pos[i + 1, k] \
            + ds * (h10 * dpos[i, k] + h11 * dpos[i + 1, k])
        for m in range(3):
            R[k, m] = (1.0 - u) * rot[i, k, m] + u * rot[i + 1, k, m]


@njit
def project(ds, pos, dpos, rot, p, s_guess, r, R):
    """Arc length s of the foot of point p on the centre line (t . (p - r(s)) = 0), refined
    from s_guess by fixed-point steps; fills r and R at that s."""
    s = s_guess
    for _ in range(4):
        frame_at(ds, pos, dpos, rot, s, r, R)
        step = (R[0, 0] * (p[0] - r[0]) + R[1, 0] * (p[1] - r[1]) + R[2, 0] * (p[2] - r[2]))
        s += step
        if abs(step) < 1e-10:
            break
    frame_at(ds, pos, dpos, rot, s, r, R)
    return s


@njit
def _mv(M, x0, x1, x2):
    """M x for a 3 x 3 matrix and a 3-vector given by its components (a tuple): numba's @
    calls BLAS, whose overhead exceeds the 15 flops."""
    return (M[0, 0] * x0 + M[0, 1] * x1 + M[0, 2] * x2,
            M[1, 0] * x0 + M[1, 1] * x1 + M[1, 2] * x2,
            M[2, 0] * x0 + M[2, 1] * x1 + M[2, 2] * x2)


@njit
def _mtv(M, x0, x1, x2):
    """M^T x, as _mv."""
    return (M[0, 0] * x0 + M[1, 0] * x1 + M[2, 0] * x2,
            M[0, 1] * x0 + M[1, 1] * x1 + M[2, 1] * x2,
            M[0, 2] * x0 + M[1, 2] * x1 + M[2, 2] * x2)


@njit
def _wheelset(q, qt, o, base, flexible, par, ds, pos, dpos, rot, tables, s_guess, force, diag,
              row, contacts, r, R):
    """Contact forces of one wheelset (node offset o, track offset base) added to force;
    returns its arc length [m]. r (3,), R (3, 3): work arrays for its track frame."""
    s_w = project(ds, pos, dpos, rot, q[o:o + 3], s_guess, r, R)
    A = rotation_vector_matrix(q[o + 3], q[o + 4], q[o + 5])
    om = _mv(A, qt[o + 3], qt[o + 4], qt[o + 5])
    d = _mtv(R, q[o] - r[0], q[o + 1] - r[1], q[o + 2] - r[2])  # centre in the track frame
    vt = _mtv(R, qt[o], qt[o + 1], qt[o + 2])   # its velocity, track-frame components
    wt = _mtv(R, om[0], om[1], om[2])            # angular velocity, track-frame components
    axle = _mtv(R, A[0, 1], A[1, 1], A[2, 1])
    # non-spinning axle frame: ex forward, ey along the axle, ez = ex x axle up
    norm = math.sqrt(axle[1] * axle[1] + axle[0] * axle[0])
    ex0, ex1 = axle[1] / norm, -axle[0] / norm
    ez = (ex1 * axle[2], -ex0 * axle[2], ex0 * axle[1] - ex1 * axle[0])
    roll = math.asin(max(-1.0, min(1.0, axle[2])))
    yaw = math.atan2(-axle[0], axle[1])
    V = max(abs(vt[0]), 0.1)
    h = par[P_HALF_BASE]
    r0 = par[P_R0]
    mu = par[P_MU]
    G = par[P_G]
    nu = par[P_NU]
    u0, hu, wtab, hs, rtab, place, segments, wheel_bounds = tables
    fw0 = fw1 = fw2 = 0.0          # force and moment (about the centre) on the wheelset,
    mw0 = mw1 = mw2 = 0.0          # track-frame components
    y_t = q[base + 2] if flexible else 0.0
    vy_t = qt[base + 2] if flexible else 0.0
    for side in range(2):
        e = 1.0 if side == 0 else -1.0
        z_t = q[base + side] if flexible else 0.0
        vz_t = qt[base + side] if flexible else 0.0
        # the wheel profile's origin (r0 below the axle at s0/2), relative to its rail
        dy = e * (d[1] + e * h * axle[1] - r0 * ez[1] - y_t) - h
        dz = d[2] + e * h * axle[2] - r0 * ez[2] - z_t
        nc = gap.wheel_contacts(dy, dz, e * roll, u0, hu, wtab, hs, rtab, place, segments,
                                wheel_bounds, 0.0, contacts, e * yaw)
        for field in (D_XI, D_ETA, D_SPIN, D_GAMMA, D_RADIUS, D_A, D_B):  # lifted: zeros
            diag[row + side, field] = 0.0
        q_sum = 0.0
        n_sum = 0.0
        n_max = 0.0
        gamma_max = 0.0
        for k in range(nc):
            gam = contacts[k, gap.ANGLE]
            sg, cg = math.sin(gam), math.cos(gam)
            # contact point relative to the wheelset centre (track frame): under the yawed
            # wheel, plus the contact's lead ahead of the wheel's lowest point
            ay = y_t + e * (h + contacts[k, gap.Y]) - d[1]
            az = z_t + contacts[k, gap.Z] - d[2]
            ax = e * h * axle[0] - r0 * ez[0] + contacts[k, gap.X]
            # slip of the wheel against the rail there: v + omega x arm - rail velocity
            slip_x = vt[0] + wt[1] * az - wt[2] * ay
            slip_y = vt[1] - wt[0] * az + wt[2] * ax - vy_t
            slip_z = vt[2] + wt[0] * ay - wt[1] * ax - vz_t
            # contact frame: x = t, z = (0, -e sg, cg) into the wheel, y = z x x = (0, cg, e sg)
            xi = slip_x / V
            eta = (slip_y * cg + slip_z * e * sg) / V
            spin = (-wt[1] * e * sg + wt[2] * cg) / V
            curv_a = contacts[k, gap.A]
            curv_b = max(contacts[k, gap.B], MIN_CURVATURE_RATIO * curv_a)
            a, b, N = hertz_fast_from_penetration(contacts[k, gap.PEN], curv_a, curv_b, G, nu)
            if N <= 0.0:
                continue
            fx, fy, mz = creep_forces(a, b, xi, eta, spin, N, mu, G, nu)
            f_y = -N * e * sg + fy * cg
            f_z = N * cg + fy * e * sg
            fw0 += fx
            fw1 += f_y
            fw2 += f_z
            mw0 += ay * f_z - az * f_y
            mw1 += az * fx - ax * f_z - mz * e * sg
            mw2 += ax * f_y - ay * fx + mz * cg
            q_sum += f_z
            n_sum += f_y
            if flexible:
                force[base + side] -= f_z
                force[base + 2] -= f_y
            gamma_max = max(gamma_max, gam)
            if N > n_max:
                n_max = N
                diag[row + side, D_XI] = xi
                diag[row + side, D_ETA] = eta
                diag[row + side, D_SPIN] = spin
                diag[row + side, D_GAMMA] = gam
                diag[row + side, D_RADIUS] = contacts[k, gap.RADIUS]
                diag[row + side, D_A] = a
                diag[row + side, D_B] = b
        diag[row + side, D_Q] = q_sum
        diag[row + side, D_Y] = -e * n_sum
        diag[row + side, D_GAMMA_MAX] = gamma_max
        diag[row + side, D_CONTACTS] = nc
        diag[row + side, D_DY] = dy
        diag[row + side, D_DZ] = dz
        diag[row + side, D_THETA] = e * roll
        diag[row + side, D_PSI] = e * yaw
        diag[row + side, D_N] = n_max
    fg = _mv(R, fw0, fw1, fw2)
    mg = _mv(R, mw0, mw1, mw2)
    tl = _mtv(A, mg[0], mg[1], mg[2])
    for k in range(3):
        force[o + k] += fg[k]
        force[o + 3 + k] += tl[k]
    return s_w


@njit
def suspension(q, qt, par, force):
    """Primary suspension forces [N] and local torques [N m] added to force: at each of the
    four axle boxes a linear spring-damper in the car body's frame between the body point
    (+-a, +-b, -h_b) and the wheelset point (0, +-b, 0) [m], both in their bodies' frames, as
    Exudyn's ObjectConnectorRigidBodySpringDamper without intrinsic formulation computes it
    with zero rotational stiffness: f = K (A0^T (p1 - p0) - offset) + D A0^T (v1 - v0), in the
    body's frame, pushing the body by A0 f and the wheelset by -A0 f. par: P_SEMI_WHEELBASE ..
    P_DAMPING (SI)."""
    a = par[P_SEMI_WHEELBASE]
    b = par[P_SPRING_HALF_SPACING]
    hb = par[P_BODY_HEIGHT]
    A0 = rotation_vector_matrix(q[3], q[4], q[5])
    for j in range(2):
        o = 6 + 6 * j
        A1 = rotation_vector_matrix(q[o + 3], q[o + 4], q[o + 5])
        x0 = a if j == 0 else -a
        for side in range(2):
            y = b if side == 0 else -b
            # marker points: r0 = (x0, y, -hb) on the body, r1 = (0, y, 0) on the wheelset
            p0 = _mv(A0, x0, y, -hb)
            w0 = (qt[4] * -hb - qt[5] * y, qt[5] * x0 - qt[3] * -hb, qt[3] * y - qt[4] * x0)
            v0 = _mv(A0, w0[0], w0[1], w0[2])
            p1 = _mv(A1, 0.0, y, 0.0)
            w1 = (-qt[o + 5] * y, 0.0, qt[o + 3] * y)
            v1 = _mv(A1, w1[0], w1[1], w1[2])
            u = _mtv(A0, q[o] + p1[0] - q[0] - p0[0], q[o + 1] + p1[1] - q[1] - p0[1],
                     q[o + 2] + p1[2] - q[2] - p0[2])
            w = _mtv(A0, qt[o] + v1[0] - qt[0] - v0[0], qt[o + 1] + v1[1] - qt[1] - v0[1],
                     qt[o + 2] + v1[2] - qt[2] - v0[2])
            f0 = par[P_STIFFNESS] * u[0] + par[P_DAMPING] * w[0]
            f1 = par[P_STIFFNESS + 1] * u[1] + par[P_DAMPING + 1] * w[1]
            f2 = par[P_STIFFNESS + 2] * (u[2] - par[P_SPRING_OFFSET]) + par[P_DAMPING + 2] * w[2]
            F = _mv(A0, f0, f1, f2)
            t1 = _mtv(A1, F[0], F[1], F[2])            # on the wheelset: -F, local torque
            for k in range(3):
                force[k] += F[k]
                force[o + k] -= F[k]
            force[3] += y * f2 + hb * f1               # r0 x f, body frame
            force[4] += -hb * f0 - x0 * f2
            force[5] += x0 * f1 - y * f0
            force[o + 3] -= y * t1[2]                  # r1 x (A1^T (-F))
            force[o + 5] += y * t1[0]


@njit
def evaluate(t, q, qt, par, ds, pos, dpos, rot, tables, s_guess, force, diag):
    """Generalized forces (force, zeroed here) and diagnostics (diag, (N_DIAG_ROWS, N_DIAG)) of
    the state (t [s], q, q_t). par: parameter vector (P_*); ds, pos, dpos, rot: track-frame
    table (frame_at); tables: the contact kernel's (ContactTables.args()); s_guess (3,):
    last arc lengths of body and wheelsets [m], updated."""
    force[:] = 0.0
    flexible = par[P_FLEXIBLE] > 0.5
    contacts = np.zeros((gap.MAX_CONTACTS, gap.N_FIELDS))
    # constant speed: PD force along the tangent at the body's centre, like a coupler
    r = np.empty(3)
    R = np.empty((3, 3))
    s_b = project(ds, pos, dpos, rot, q[0:3], s_guess[0], r, R)
    s_guess[0] = s_b
    v_along = R[0, 0] * qt[0] + R[1, 0] * qt[1] + R[2, 0] * qt[2]
    f_speed = (-par[P_KP] * (s_b - par[P_S_START] - par[P_SPEED] * t)
               - par[P_KD] * (v_along - par[P_SPEED]))
    for k in range(3):
        force[k] += f_speed * R[k, 0]
    diag[4, 0] = s_b
    diag[4, 1] = f_speed
    if par[P_SUSPENSION] > 0.5:
        suspension(q, qt, par, force)
    for j in range(2):
        s_guess[1 + j] = _wheelset(q, qt, 6 + 6 * j, 18 + 3 * j, flexible, par, ds, pos, dpos,
                                   rot, tables, s_guess[1 + j], force, diag, 2 * j, contacts,
                                   r, R)
        diag[4, 2 + j] = s_guess[1 + j]


# outcomes of watch()
WATCH_OK, WATCH_NON_FINITE, WATCH_CLIMB, WATCH_LIFT, WATCH_LATERAL = range(5)


@njit
def watch(q, qt, diag, climb, lift, ds, nadal, lift_load, derail_distance, lateral_limit):
    """Running-safety watch of an accepted step on its diagnostics (one compiled call per step).

    climb, lift (4,): distances [m] over which each wheel has had Y/Q above `nadal` and Q below
    `lift_load` [N], updated with the step's distance ds [m]. Returns (outcome, wheel): WATCH_OK,
    WATCH_NON_FINITE (q, qt or diag not finite), or for the first wheel that has climbed or
    lifted over `derail_distance` [m] or stands more than `lateral_limit` [m] beside its rail,
    WATCH_CLIMB, WATCH_LIFT or WATCH_LATERAL.
    """
    for x in (q, qt):
        for k in range(x.shape[0]):
            if not math.isfinite(x[k]):
                return WATCH_NON_FINITE, -1
    for i in range(diag.shape[0]):
        for k in range(diag.shape[1]):
            if not math.isfinite(diag[i, k]):
                return WATCH_NON_FINITE, -1
    for k in range(4):
        Q = diag[k, D_Q]
        ratio = diag[k, D_Y] / max(Q, 1e-9) if Q > 0.0 else math.inf
        climb[k] = climb[k] + ds if ratio > nadal else 0.0
        lift[k] = lift[k] + ds if Q < lift_load else 0.0
    for k in range(4):
        if climb[k] >= derail_distance:
            return WATCH_CLIMB, k
        if lift[k] >= derail_distance:
            return WATCH_LIFT, k
        if abs(diag[k, D_DY]) > lateral_limit:
            return WATCH_LATERAL, k
    return WATCH_OK, -1
