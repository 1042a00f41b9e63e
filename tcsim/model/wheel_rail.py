"""Wheel-rail forces of the whole vehicle for one state: the compiled hot path of the model.

One call of :func:`evaluate` per state computes, for every wheelset and wheel, kinematics in
the route's 3-D track frame -> contact kernel (every local contact of a wheel with its rail) ->
Hertz normal force -> creepages -> fast creep forces -> forces and moments on the wheelset and
reactions on the travelling track masses, plus the constant-speed force on the car body and the
suspension's forces (the table of spring-dampers between the bodies: :func:`suspension`).
Exudyn calls it once per right-hand-side evaluation through a single ObjectGenericODE2 force
user function spanning all nodes (assembly.py), so nothing has to be cached between user
functions.

Generalized coordinates q (and velocities q_t) in the order of that object's nodes, n
wheelsets (2 or 4) and m bogie frames (0 or 2):
    0:6    car body      (global displacement, rotation vector)   velocities: (v, local omega)
    6 + 6 j: wheelset j + 1 (1 leading), the same; then 6 (1 + n + k): bogie frame k + 1
    then (flexible track only) per wheelset zL, zR, y: vertical rail displacements along the
           track normal b under each wheel and the lateral track displacement along n [m]
    (Table 1's car: body 0:6, wheelsets 6:12, 12:18, track 18:24.)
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
from tcsim.contact.fastsim import kalker_flexibilities
from tcsim.contact.hermite import hermite_weights, uniform_cell
from tcsim.contact.hertz import hertz_fast_from_penetration
from tcsim.jit import njit


# parameter vector (assembly.VehicleTrackSystem); with P_SUSPENSION 1 the linear spring-dampers
# of the suspension table are computed here (see suspension()), with 0 by Exudyn's connectors
# P_FLEXIBLE is the track model (TRACK_*); P_KT, P_KTY, P_CTY: the massless track's vertical
# stiffness, lateral stiffness [N/m] and damping [N s/m]; P_QS_TOLERANCE: the residual [N] to
# which its quasi-static balances are solved; P_SPIN_DYNAMIC 1: its wheelsets' spins integrated
# with their inertia (the paper's), 0: their quasi-static balance (_wheelset_massless); P_CT:
# the rail damper [N s/m] at the quasi-static rail's rate (0: none)
(P_SPEED, P_S_START, P_KP, P_KD, P_R0, P_HALF_BASE, P_MU, P_G, P_NU, P_FLEXIBLE, P_SUSPENSION,
 P_WHEELSETS, P_TRACK_BASE, P_KT, P_KTY, P_CTY, P_QS_TOLERANCE, P_SPIN_DYNAMIC, P_CT) = range(19)
N_PARAMETERS = 19
TRACK_RIGID, TRACK_DISCRETE, TRACK_MASSLESS = 0, 1, 2
# suspension table, one row per element between body i and body j (node offsets in q): marker
# points in the bodies' frames [m], stiffness [N/m], damping [N s/m] and offset [m] in body i's
# frame, its kind and argument
E_I, E_J = 0, 1
E_RI, E_RJ, E_K, E_C, E_OFFSET = 2, 5, 8, 11, 14
E_KIND, E_ARG = 17, 18
N_ELEMENT = 19
# kinds: a linear spring-damper (Exudyn's connector, the exact path when P_SUSPENSION is 0);
# a lateral bump stop (E_K + 1 beyond the clearance E_ARG); an anti-roll bar (torsional
# stiffness E_ARG [N m/rad] through vertical links at (x, +-y, z) of E_RI, E_RJ)
KIND_LINEAR, KIND_BUMP_STOP, KIND_ANTI_ROLL = 0, 1, 2
MIN_CURVATURE_RATIO = 1e-3  # conformal contacts (B <= 0): B taken as this times A (Hertz fast
#                             path range); a non-Hertzian patch would need a multi-zone model

# diagnostics per wheel, rows 0..2 n - 1 = 1L, 1R, 2L, 2R, ...: Q and Y (as in simulate.py),
# creepages, contact angle and rolling radius of the most loaded contact, largest contact angle,
# number of contacts, lateral offset of the wheel from its rail [m], largest normal force [N];
# the contact kernel's other inputs (dz [m], theta, psi [rad]; dy is D_DY) and the most loaded
# contact's Hertz semi-axes a, b [m] (benchmarks/simulation.py replays the kernels on them)
# (massless track) the rail's displacement under the wheel along b and the track's lateral one
# under the wheelset [m]
(D_Q, D_Y, D_XI, D_ETA, D_SPIN, D_GAMMA, D_GAMMA_MAX, D_CONTACTS, D_DY, D_RADIUS,
 D_N, D_DZ, D_THETA, D_PSI, D_A, D_B, D_RAIL_Z, D_RAIL_Y) = range(18)
N_DIAG = 18
# row 2 n (summary_row): arc length of the body [m], speed-holding force [N], arc lengths of the
# wheelsets [m]


def wheel_names(wheelsets: int) -> tuple:
    """("1L", "1R", "2L", "2R", ...): wheelset 1 leading, L the left wheel."""
    return tuple(f"{j}{side}" for j in range(1, wheelsets + 1) for side in "LR")


def summary_row(wheelsets: int) -> int:
    """The diagnostics' row of the body's arc length and the speed force."""
    return 2 * wheelsets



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
def _axle_state(q, qt, o, ds, pos, dpos, rot, s_guess, r, R):
    """The wheelset at node offset o in its track frame (r, R filled): arc length s_w [m], its
    rotation A, centre d, velocity vt, angular velocity wt, axle direction (track-frame
    components), the non-spinning axle frame's up axis ez, roll and yaw [rad], forward speed V."""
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
    return s_w, A, d, vt, wt, axle, ez, roll, yaw, V


@njit
def _kernel_inputs(diag, wheel, nc, dy, dz, theta, psi):
    """A wheel's contact count and its contact kernel's inputs into its diagnostics' row."""
    diag[wheel, D_CONTACTS] = nc
    diag[wheel, D_DY] = dy
    diag[wheel, D_DZ] = dz
    diag[wheel, D_THETA] = theta
    diag[wheel, D_PSI] = psi


@njit
def _contact_constants(par):
    """Half the contact distance, the rolling radius [m], friction, G [Pa] and nu of par."""
    return par[P_HALF_BASE], par[P_R0], par[P_MU], par[P_G], par[P_NU]


@njit
def _wheelset(q, qt, o, base, flexible, par, ds, pos, dpos, rot, tables, s_guess, force, diag,
              row, contacts, r, R):
    """Contact forces of one wheelset (node offset o, track offset base) added to force;
    returns its arc length [m]. r (3,), R (3, 3): work arrays for its track frame."""
    s_w, A, d, vt, wt, axle, ez, roll, yaw, V = _axle_state(q, qt, o, ds, pos, dpos, rot,
                                                             s_guess, r, R)
    h, r0, mu, G, nu = _contact_constants(par)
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
        _kernel_inputs(diag, row + side, nc, dy, dz, e * roll, e * yaw)
        diag[row + side, D_N] = n_max
    fg = _mv(R, fw0, fw1, fw2)
    mg = _mv(R, mw0, mw1, mw2)
    tl = _mtv(A, mg[0], mg[1], mg[2])
    for k in range(3):
        force[o + k] += fg[k]
        force[o + 3 + k] += tl[k]
    return s_w


@njit
def _relative(q, qt, oi, oj, Ai, Aj, el):
    """Displacement u and velocity w of element el's marker on body j relative to its marker on
    body i, in body i's frame (Exudyn's ObjectConnectorRigidBodySpringDamper without intrinsic
    formulation: u = Ai^T (pj - pi), w = Ai^T (vj - vi))."""
    ri0, ri1, ri2 = el[E_RI], el[E_RI + 1], el[E_RI + 2]
    rj0, rj1, rj2 = el[E_RJ], el[E_RJ + 1], el[E_RJ + 2]
    p0 = _mv(Ai, ri0, ri1, ri2)
    w0 = (qt[oi + 4] * ri2 - qt[oi + 5] * ri1, qt[oi + 5] * ri0 - qt[oi + 3] * ri2,
          qt[oi + 3] * ri1 - qt[oi + 4] * ri0)
    v0 = _mv(Ai, w0[0], w0[1], w0[2])
    p1 = _mv(Aj, rj0, rj1, rj2)
    w1 = (qt[oj + 4] * rj2 - qt[oj + 5] * rj1, qt[oj + 5] * rj0 - qt[oj + 3] * rj2,
          qt[oj + 3] * rj1 - qt[oj + 4] * rj0)
    v1 = _mv(Aj, w1[0], w1[1], w1[2])
    u = _mtv(Ai, q[oj] + p1[0] - q[oi] - p0[0], q[oj + 1] + p1[1] - q[oi + 1] - p0[1],
             q[oj + 2] + p1[2] - q[oi + 2] - p0[2])
    w = _mtv(Ai, qt[oj] + v1[0] - qt[oi] - v0[0], qt[oj + 1] + v1[1] - qt[oi + 1] - v0[1],
             qt[oj + 2] + v1[2] - qt[oi + 2] - v0[2])
    return u, w


@njit
def _apply(force, oi, oj, Ai, Aj, el, f0, f1, f2):
    """The element's force f (body i's frame) pushing body i by Ai f at its marker and body j by
    -Ai f at its marker: global forces and local torques added to force."""
    ri0, ri1, ri2 = el[E_RI], el[E_RI + 1], el[E_RI + 2]
    rj0, rj1, rj2 = el[E_RJ], el[E_RJ + 1], el[E_RJ + 2]
    F = _mv(Ai, f0, f1, f2)
    t1 = _mtv(Aj, F[0], F[1], F[2])
    for k in range(3):
        force[oi + k] += F[k]
        force[oj + k] -= F[k]
    force[oi + 3] += ri1 * f2 - ri2 * f1           # ri x f, body i's frame
    force[oi + 4] += ri2 * f0 - ri0 * f2
    force[oi + 5] += ri0 * f1 - ri1 * f0
    force[oj + 3] -= rj1 * t1[2] - rj2 * t1[1]     # rj x (Aj^T (-F))
    force[oj + 4] -= rj2 * t1[0] - rj0 * t1[2]
    force[oj + 5] -= rj0 * t1[1] - rj1 * t1[0]


@njit
def suspension(q, qt, elements, rotations, force, linear):
    """Suspension forces [N] and local torques [N m] of the elements (rows of the suspension
    table, E_*) added to force; rotations: the bodies' rotation matrices (node k at offset 6 k).
    linear: the linear spring-dampers too (else only the bump stops and anti-roll bars, which
    have no Exudyn connector). A linear element is Exudyn's connector with zero rotational
    stiffness: f = K (u - offset) + D w in body i's frame."""
    for n in range(elements.shape[0]):
        el = elements[n]
        kind = int(el[E_KIND])
        if kind == KIND_LINEAR and not linear:
            continue
        oi, oj = int(el[E_I]), int(el[E_J])
        Ai, Aj = rotations[oi // 6], rotations[oj // 6]
        u, w = _relative(q, qt, oi, oj, Ai, Aj, el)
        if kind == KIND_LINEAR:
            f0 = el[E_K] * (u[0] - el[E_OFFSET]) + el[E_C] * w[0]
            f1 = el[E_K + 1] * (u[1] - el[E_OFFSET + 1]) + el[E_C + 1] * w[1]
            f2 = el[E_K + 2] * (u[2] - el[E_OFFSET + 2]) + el[E_C + 2] * w[2]
            _apply(force, oi, oj, Ai, Aj, el, f0, f1, f2)
        elif kind == KIND_BUMP_STOP:
            gap_y = max(-el[E_ARG], min(el[E_ARG], u[1]))
            if u[1] != gap_y:
                _apply(force, oi, oj, Ai, Aj, el, 0.0, el[E_K + 1] * (u[1] - gap_y), 0.0)
        else:
            # the right link mirrors the left one; the bar's moment k phi, phi = (uL - uR) / 2y
            right = el.copy()
            right[E_RI + 1] = -el[E_RI + 1]
            right[E_RJ + 1] = -el[E_RJ + 1]
            ur, _ = _relative(q, qt, oi, oj, Ai, Aj, right)
            y = el[E_RI + 1]
            f = el[E_ARG] * (u[2] - ur[2]) / (4.0 * y * y)
            _apply(force, oi, oj, Ai, Aj, el, 0.0, 0.0, f)
            _apply(force, oi, oj, Ai, Aj, right, 0.0, 0.0, -f)


@njit
def evaluate(t, q, qt, par, elements, ds, pos, dpos, rot, tables, s_guess, force, diag):
    """Generalized forces (force, zeroed here) and diagnostics (diag, (2 n + 1, N_DIAG)) of the
    state (t [s], q, q_t). par: parameter vector (P_*); elements: the suspension table (E_*);
    ds, pos, dpos, rot: track-frame table (frame_at); tables: the contact kernel's
    (ContactTables.args()); s_guess (1 + n,): last arc lengths of body and wheelsets [m],
    updated."""
    force[:] = 0.0
    model = int(par[P_FLEXIBLE])
    flexible = model == TRACK_DISCRETE
    wheelsets = int(par[P_WHEELSETS])
    base = int(par[P_TRACK_BASE])
    row = 2 * wheelsets
    contacts = np.zeros((gap.MAX_CONTACTS, gap.N_FIELDS))
    patch = np.empty((2 * gap.MAX_CONTACTS, N_PATCH))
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
    diag[row, 0] = s_b
    diag[row, 1] = f_speed
    if elements.shape[0] > 0:
        bodies = base // 6
        rotations = np.empty((bodies, 3, 3))
        for k in range(bodies):
            rotations[k] = rotation_vector_matrix(q[6 * k + 3], q[6 * k + 4], q[6 * k + 5])
        suspension(q, qt, elements, rotations, force, par[P_SUSPENSION] > 0.5)
    for j in range(wheelsets):
        if model == TRACK_MASSLESS:
            warm = s_guess[1 + wheelsets + N_WARM * j:1 + wheelsets + N_WARM * (j + 1)]
            s_guess[1 + j] = _wheelset_massless(q, qt, 6 + 6 * j, base + j, par, ds, pos, dpos,
                                                rot, tables, s_guess[1 + j], warm, force, diag,
                                                2 * j, contacts, patch, r, R)
        else:
            s_guess[1 + j] = _wheelset(q, qt, 6 + 6 * j, base + 3 * j, flexible, par, ds, pos,
                                       dpos, rot, tables, s_guess[1 + j], force, diag, 2 * j,
                                       contacts, r, R)
        diag[row, 2 + j] = s_guess[1 + j]


# the massless track's quasi-static balances (_wheelset_massless): the contacts of a wheelset
# found at the rails' undeflected height, one row each: wheel side (0 left), contact angle,
# arm (x, y, z) from the wheelset centre [m], Hertz curvatures A, B [1/m], penetration [m]
M_SIDE, M_GAMMA, M_AX, M_AY, M_AZ, M_CA, M_CB, M_PEN, M_RADIUS = range(9)
N_PATCH = 9
N_WARM = 4             # per wheelset: rail deflections L, R [m], lateral rate [m/s], spin [rad/s]
QS_ITERATIONS = 20
# residuals of the balances [N] (torques [N m] over the rolling radius): in the time
# integration (2e-7 of a wheel load: the rates' errors lie far below DOPRI5's tolerances) and
# for the static equilibrium's Newton method, which differentiates them
QS_TOLERANCE = 1e-2
QS_TOLERANCE_SETUP = 1e-7


@njit
def _wheelset_massless(q, qt, o, base, par, ds, pos, dpos, rot, tables, s_guess, warm, force,
                       diag, row, contacts, patch, r, R):
    """Contact forces of one wheelset on the massless track (node offset o, its lateral element
    at base) added to force; returns its arc length [m].

    Solved with the contact for the state, quasi-statically, by Newton's method (diagonal
    Jacobians: Hertz's dN/dpen = 1.5 N / pen and the linear Kalker coefficients; warm-started
    from the last call, warm (N_WARM,), to par[P_QS_TOLERANCE]):
    - each rail's deflection w (down along b): k_t w = the contact force along b (the pad spring
      in series with Hertz; every contact's penetration less w cos(gamma)), with par[P_CT] > 0
      k_t w + c_t dw/dt, dw/dt the rail's quasi-static rate;
    - the lateral element (k_ty, c_ty in parallel, in series with the contact): its rate from
      k_ty y + c_ty dy/dt = -(lateral contact force on the wheelset), y = qt[base];
      force[base] = dy/dt (a unit mass whose velocity is y: Exudyn integrates it explicitly);
    - the wheelset's spin from the balance of the longitudinal creep forces about the axle (no
      traction or braking): the creepages use that spin, and the axle torque is left out of the
      spinning body, whose spin then carries only its gyroscopic part. With par[P_SPIN_DYNAMIC]
      the spin is the body's, driven by the axle torque as on the paper's track (its
      relaxation, about 0.3 ms, then holds the step).
    """
    s_w, A, d, vt, wt, axle, ez, roll, yaw, V = _axle_state(q, qt, o, ds, pos, dpos, rot,
                                                             s_guess, r, R)
    h, r0, mu, G, nu = _contact_constants(par)
    kt, kty, cty = par[P_KT], par[P_KTY], par[P_CTY]
    u0, hu, wtab, hs, rtab, place, segments, wheel_bounds = tables
    y_t = qt[base]
    n = 0
    for side in range(2):
        e = 1.0 if side == 0 else -1.0
        dy = e * (d[1] + e * h * axle[1] - r0 * ez[1] - y_t) - h
        dz = d[2] + e * h * axle[2] - r0 * ez[2]
        nc = gap.wheel_contacts(dy, dz, e * roll, u0, hu, wtab, hs, rtab, place, segments,
                                wheel_bounds, 0.0, contacts, e * yaw)
        for k in range(nc):
            patch[n, M_SIDE] = side
            patch[n, M_GAMMA] = contacts[k, gap.ANGLE]
            patch[n, M_AX] = e * h * axle[0] - r0 * ez[0] + contacts[k, gap.X]
            patch[n, M_AY] = y_t + e * (h + contacts[k, gap.Y]) - d[1]
            patch[n, M_AZ] = contacts[k, gap.Z] - d[2]
            patch[n, M_CA] = contacts[k, gap.A]
            patch[n, M_CB] = max(contacts[k, gap.B], MIN_CURVATURE_RATIO * contacts[k, gap.A])
            patch[n, M_PEN] = contacts[k, gap.PEN]
            patch[n, M_RADIUS] = contacts[k, gap.RADIUS]
            n += 1
        _kernel_inputs(diag, row + side, nc, dy, dz, e * roll, e * yaw)
        diag[row + side, D_RAIL_Y] = y_t
    w = np.empty(2)
    w[0], w[1], vy, dspin = warm[0], warm[1], warm[2], warm[3]
    dynamic = par[P_SPIN_DYNAMIC] > 0.5
    rz = np.empty(2)
    jz = np.empty(2)
    vz = np.empty(2)
    nz = np.empty(2)
    ct = par[P_CT]
    for it in range(QS_ITERATIONS):
        wx, wy, wz = wt[0] + dspin * axle[0], wt[1] + dspin * axle[1], wt[2] + dspin * axle[2]
        fw0 = fw1 = fw2 = 0.0
        mw0 = mw1 = mw2 = 0.0
        r_y, j_y = kty * y_t + cty * vy, cty
        r_s = j_s = 0.0
        for side in range(2):
            rz[side], jz[side] = kt * w[side], kt
            vz[side] = nz[side] = 0.0
            for field in (D_Q, D_Y, D_XI, D_ETA, D_SPIN, D_GAMMA, D_GAMMA_MAX, D_RADIUS, D_A,
                          D_B, D_N):
                diag[row + side, field] = 0.0
        for i in range(n):
            side = int(patch[i, M_SIDE])
            e = 1.0 if side == 0 else -1.0
            gam = patch[i, M_GAMMA]
            sg, cg = math.sin(gam), math.cos(gam)
            pen = patch[i, M_PEN] - w[side] * cg
            ax, ay, az = patch[i, M_AX], patch[i, M_AY], patch[i, M_AZ] - w[side]
            slip_x = vt[0] + wy * az - wz * ay
            slip_y = vt[1] - wx * az + wz * ax - vy
            slip_z = vt[2] + wx * ay - wy * ax
            xi = slip_x / V
            eta = (slip_y * cg + slip_z * e * sg) / V
            spin = (-wy * e * sg + wz * cg) / V
            a, b, N = hertz_fast_from_penetration(pen, patch[i, M_CA], patch[i, M_CB], G, nu)
            if N <= 0.0:
                continue
            fx, fy, mz = creep_forces(a, b, xi, eta, spin, N, mu, G, nu)
            f_y = -N * e * sg + fy * cg
            f_z = N * cg + fy * e * sg
            m0 = ay * f_z - az * f_y
            m1 = az * fx - ax * f_z - mz * e * sg
            m2 = ax * f_y - ay * fx + mz * cg
            fw0 += fx
            fw1 += f_y
            fw2 += f_z
            mw0 += m0
            mw1 += m1
            mw2 += m2
            l1, l2, _ = kalker_flexibilities(a, b, G, nu)
            # the balances' residuals and their diagonal derivatives (linear creep)
            rz[side] -= f_z
            jz[side] += 1.5 * N / pen * cg * cg
            vz[side] += N * (vt[2] + wx * ay - wy * ax)
            nz[side] += N
            r_y += f_y
            j_y += 8.0 * a * a * b / (3.0 * l2) * cg * cg / V
            lever = axle[1] * az - axle[2] * ay
            r_s += m0 * axle[0] + m1 * axle[1] + m2 * axle[2]
            j_s += 8.0 * a * a * b / (3.0 * l1) * lever * lever / V
            d_row = row + side
            diag[d_row, D_Q] += f_z
            diag[d_row, D_Y] -= e * f_y
            diag[d_row, D_GAMMA_MAX] = max(diag[d_row, D_GAMMA_MAX], gam)
            if N > diag[d_row, D_N]:
                diag[d_row, D_N] = N
                diag[d_row, D_XI] = xi
                diag[d_row, D_ETA] = eta
                diag[d_row, D_SPIN] = spin
                diag[d_row, D_GAMMA] = gam
                diag[d_row, D_RADIUS] = patch[i, M_RADIUS]
                diag[d_row, D_A] = a
                diag[d_row, D_B] = b
        for side in range(2):
            # c_t dw/dt, the rail following the wheel's (load-weighted) vertical velocity by
            # Hertz's share k_H / (k_t + k_H): the series Kelvin element far below its 1 kHz
            # corner, so no stiff mode
            if nz[side] > 0.0:
                rz[side] -= ct * (jz[side] - kt) / jz[side] * vz[side] / nz[side]
        if dynamic:
            r_s = j_s = 0.0
        if (max(abs(rz[0]), abs(rz[1]), abs(r_y), abs(r_s) / r0) < par[P_QS_TOLERANCE]
                or it == QS_ITERATIONS - 1):
            break
        for side in range(2):
            w[side] -= rz[side] / jz[side]
        vy -= r_y / j_y
        if j_s > 0.0:
            dspin += r_s / j_s
    warm[0], warm[1], warm[2], warm[3] = w[0], w[1], vy, dspin
    diag[row, D_RAIL_Z] = -w[0]
    diag[row + 1, D_RAIL_Z] = -w[1]
    fg = _mv(R, fw0, fw1, fw2)
    mg = _mv(R, mw0, mw1, mw2)
    tl = _mtv(A, mg[0], mg[1], mg[2])
    for k in range(3):
        force[o + k] += fg[k]
    force[o + 3] += tl[0]
    if dynamic:
        force[o + 4] += tl[1]
    force[o + 5] += tl[2]   # (quasi-static spin) the axle torque is balanced by the spin
    force[base] = vy
    return s_w


# outcomes of watch()
WATCH_OK, WATCH_NON_FINITE, WATCH_CLIMB, WATCH_LIFT, WATCH_LATERAL = range(5)


@njit
def watch(q, qt, diag, climb, lift, ds, nadal, lift_load, derail_distance, lateral_limit):
    """Running-safety watch of an accepted step on its diagnostics (one compiled call per step).

    climb, lift (2 n,): distances [m] over which each wheel has had Y/Q above `nadal` and Q below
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
    wheels = climb.shape[0]
    for k in range(wheels):
        Q = diag[k, D_Q]
        ratio = diag[k, D_Y] / max(Q, 1e-9) if Q > 0.0 else math.inf
        climb[k] = climb[k] + ds if ratio > nadal else 0.0
        lift[k] = lift[k] + ds if Q < lift_load else 0.0
    for k in range(wheels):
        if climb[k] >= derail_distance:
            return WATCH_CLIMB, k
        if lift[k] >= derail_distance:
            return WATCH_LIFT, k
        if abs(diag[k, D_DY]) > lateral_limit:
            return WATCH_LATERAL, k
    return WATCH_OK, -1
