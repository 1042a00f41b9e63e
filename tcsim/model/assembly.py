"""The vehicle-track system as an Exudyn multibody system.

Bodies: car body, wheelsets (two, or four under two bogies) and bogie frames, rigid, six
degrees of freedom each (rotation-vector nodes for Exudyn's explicit Lie-group solvers; wheelset
spin free, driven by the creep forces). Suspension (:func:`suspension_elements`): linear
spring-dampers in three directions at the axle boxes (the primary: car body or bogie frame to
wheelset) and per bogie side (the secondary: bogie frame to car body, its dampers, yaw
dampers), as ``CreateRigidBodySpringDamper`` in the first body's frame (Tait-Bryan formulation
so that the wheelset's spin does not turn the spring frame; zero rotational stiffness); the
anti-roll bars and lateral bump stops, which no Exudyn connector models, are compiled only.
The springs' vertical pre-loads carry the weight above them at the nominal geometry (car body
h_b and frames h_f over the axles), so that geometry is the static one. Their forces are computed
in the compiled user function (wheel_rail.suspension, the same formula as Exudyn's connector;
Exudyn's own evaluation of the freight car's four connectors costs 2.7 us per right-hand side,
10 % of a run); the connectors stay in the system, inactive, so that the SolutionViewer shows
them, and ``compiled_suspension=False`` makes them the exact path.

Track (flexible): one rail mass under each wheel along the track normal and one track mass under
each wheelset along the track's lateral axis, on their springs and dampers to the ground,
travelling with the wheels (one NodeGenericODE2 + ObjectGenericODE2 with the matrices built in;
the rail's own weight is taken as carried by its pre-loaded spring). Track (massless): the same
springs and dampers without the masses; the rails' deflections and the wheelsets' spins are
solved quasi-statically inside the contact evaluation (wheel_rail._wheelset_massless), and one
lateral first-order element per wheelset is integrated as the velocity of a unit-mass
coordinate (NodeGenericODE2 + ObjectGenericODE2 with an identity mass matrix) whose
acceleration the contact object sets to the element's rate.

Wheel-rail contact and the constant-speed force: ONE ObjectGenericODE2 over all nodes (bodies
and track, wheel_rail's order), with no mass of its own and a force user function that calls the compiled
:func:`wheel_rail.evaluate` once per right-hand side evaluation; the contact reactions on the
track masses come from it too, so one contact evaluation serves every body of a state. The
calls that repeat an earlier state bit for bit (the first stage of each DOPRI5 step, and of a
step retried after a rejection) are answered without a new evaluation.

Constant speed: a PD force on the car body's centre of mass along the track tangent, tracking
s_ref(t) = s_start + v t (a coupler to a locomotive at constant speed).
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.optimize import brentq

import exudyn as exu
from exudyn.itemInterface import (NodeGenericODE2, ObjectGenericODE2, ObjectGround,
                                  VObjectGenericODE2, VObjectGround)
from exudyn.utilities import RigidBodyInertia

from tcsim.contact.gap import ContactTables
from tcsim.contact.layout import ContactSetup
from tcsim.contact.profiles import named_profile

from . import wheel_rail as wr
from .parameters import GRAVITY, TrackParameters, VehicleParameters

TABLE_SPACING = 0.1  # m, grid of the track-frame table used in the hot path
SPEED_FREQUENCY = 1.0  # Hz, natural frequency of the speed holding PD force (critically damped)


class TrackTable:
    """Track frame sampled on a uniform grid of s for the compiled hot path."""

    def __init__(self, route, ds=TABLE_SPACING):
        n = int(math.ceil(route.length / ds)) + 1
        s = np.linspace(0.0, route.length, n)
        f = route.frame(s)
        self.ds = float(s[1] - s[0])
        self.s = s
        self.position = np.ascontiguousarray(f.position)
        self.d_position = np.ascontiguousarray(f.d_position)
        self.rotation = np.ascontiguousarray(f.rotation)


class VehicleTrackSystem:
    """The Exudyn system of a vehicle on a discrete track along a route at constant speed.

    route : tcsim.geometry.Route; vehicle, track : parameter dataclasses; speed [m/s];
    s_start [m]: the car body's centre of mass at t = 0 (on a straight, in static equilibrium);
    disturbance [m]: lateral displacement of the leading wheelset out of that equilibrium;
    body_lift [m]: the car body raised out of it along the track normal;
    compiled_suspension: the suspension's linear spring-dampers from the compiled user function
    (True) or from Exudyn's connectors (False, the slower exact path).
    """

    def __init__(self, route, vehicle: VehicleParameters, track: TrackParameters, speed: float,
                 s_start: float, disturbance: float = 0.0, body_lift: float = 0.0,
                 compiled_suspension: bool = True):
        if not speed > 0:
            raise ValueError(f"speed must be > 0 m/s, got {speed!r}")
        a = vehicle.semi_wheelbase
        if not (a <= s_start <= route.length - a):
            raise ValueError(f"s_start = {s_start} m puts a wheelset off the route "
                             f"[0, {route.length:.2f}] m")
        if abs(route.s0 - vehicle.contact_distance) > 1e-9:
            raise ValueError(f"the route's cant uses s0 = {route.s0} m but the vehicle's contact "
                             f"distance is {vehicle.contact_distance} m")
        self.route, self.vehicle, self.track = route, vehicle, track
        self.speed, self.s_start = float(speed), float(s_start)
        self.table = TrackTable(route)
        self.flexible = not track.rigid and not track.massless   # the track masses
        self.massless = track.massless
        self.wheelsets = vehicle.wheelsets
        self.bogies = 0 if vehicle.bogie is None else 2
        self.track_base = 6 * (1 + self.wheelsets + self.bogies)   # offset of the track masses
        m_total = vehicle.total_mass
        omega = 2 * math.pi * SPEED_FREQUENCY
        p = np.zeros(wr.N_PARAMETERS)
        p[wr.P_SPEED], p[wr.P_S_START] = self.speed, self.s_start
        p[wr.P_KP], p[wr.P_KD] = m_total * omega**2, 2 * m_total * omega
        self.contact = contact_tables(vehicle)
        p[wr.P_R0], p[wr.P_HALF_BASE] = vehicle.rolling_radius, self.contact.half_base
        p[wr.P_MU], p[wr.P_G] = vehicle.friction, vehicle.shear_modulus
        p[wr.P_NU] = vehicle.poisson_ratio
        p[wr.P_FLEXIBLE] = (wr.TRACK_DISCRETE if self.flexible else
                            wr.TRACK_MASSLESS if self.massless else wr.TRACK_RIGID)
        p[wr.P_KT], p[wr.P_KTY] = track.vertical_stiffness, track.lateral_stiffness
        p[wr.P_CTY] = track.lateral_damping
        p[wr.P_CT] = track.vertical_damping if track.rail_damper == "reduced" else 0.0
        p[wr.P_SPIN_DYNAMIC] = 1.0 if track.spin == "dynamic" else 0.0
        p[wr.P_QS_TOLERANCE] = wr.QS_TOLERANCE_SETUP     # QS_TOLERANCE once set up (below)
        self.compiled_suspension = bool(compiled_suspension)
        p[wr.P_SUSPENSION] = 1.0 if self.compiled_suspension else 0.0
        p[wr.P_WHEELSETS] = self.wheelsets
        p[wr.P_TRACK_BASE] = self.track_base
        self.parameters = p
        self.elements = suspension_elements(vehicle)
        self.contact_args = self.contact.args()
        self._frames = {}          # track frames of the set-up, by arc length
        self.n = self.track_base + track_coordinates(track) * self.wheelsets
        self.s_guess = np.array([s_start] + [s_start + x for x in vehicle.wheelset_positions]
                                + [0.0] * (wr.N_WARM * self.wheelsets if self.massless else 0))
        self.force = np.zeros(self.n)
        self.summary_row = wr.summary_row(self.wheelsets)
        self.wheel_names = wr.wheel_names(self.wheelsets)
        self.diag = np.zeros((self.summary_row + 1, wr.N_DIAG))
        tab = self.table           # wr.evaluate's arguments after the state, bound once
        self._kernel_args = (p, self.elements, tab.ds, tab.position, tab.d_position,
                             tab.rotation, self.contact_args, self.s_guess, self.force,
                             self.diag)
        self.evaluations = 0       # contact evaluations and the wall time spent in them [s]
        self.contact_time = 0.0
        self.repeated = 0          # calls answered from an earlier one (_force_user_function)
        self._last_call = self._step_start = (None, None)
        self.last_time = 0.0
        self.q0, self.v0 = self._static_state()
        self._rhs_solver = None            # Exudyn solver of accelerations(), made when needed
        self._build()
        if self._on_straight():
            self._steady_state()
        if disturbance or body_lift:
            self.q0[6:9] += disturbance * self._frame(s_start + a)[1][:, 1]
            self.q0[0:3] += body_lift * self._frame(s_start)[1][:, 2]
            self._set_initial(self.q0, self.v0)
        p[wr.P_QS_TOLERANCE] = wr.QS_TOLERANCE

    # -- hot path -------------------------------------------------------------------------
    def evaluate(self, t, q, q_t):
        """Generalized forces of the contact object for the state (q, q_t) at t [s]."""
        start = time.perf_counter()
        wr.evaluate(t, q, q_t, *self._kernel_args)
        self.evaluations += 1
        self.last_time = t
        self.contact_time += time.perf_counter() - start
        return self.force

    def _force_user_function(self, mbs, t, item, q, q_t):
        # Exudyn's DOPRI5 evaluates all seven stages of a step, though the first is the state
        # the step before ended in, and a retried step starts from the rejected try's: both
        # come again as equal lists and are answered from the last call or the step's first.
        # A list crosses back faster than an array (0.7 us a call); numba must not take lists.
        call = (t, q, q_t)
        last = self._last_call
        if call == last[0]:
            self._step_start = last
            self.repeated += 1
            return last[1]
        if call == self._step_start[0]:
            self.repeated += 1
            return self._step_start[1]
        forces = self.evaluate(t, q + self.qref, np.asarray(q_t, dtype=float)).tolist()
        self._last_call = (call, forces)
        return forces

    # -- initial state ----------------------------------------------------------------------
    def _track_frame(self, s):
        """The route's frame at arc length s [m] (the set-up asks for the same three again and
        again, and one frame costs 1 ms)."""
        if s not in self._frames:
            self._frames[s] = self.route.frame(np.array([s]))
        return self._frames[s]

    def _frame(self, s):
        f = self._track_frame(s)
        return f.position[0], f.rotation[0]

    def _static_state(self):
        """Coordinates and velocities (contact-object order, global positions) of the static
        equilibrium at s_start: rails deflected by the wheel loads, wheels pressed into the
        rails by their Hertzian penetration, wheelsets spinning at v / r_rolling."""
        veh = self.vehicle
        frames = 0.0 if veh.bogie is None else veh.bogie.frame_mass
        wheelset_load = (veh.body_mass / self.wheelsets + frames + veh.wheelset_mass) * GRAVITY
        q = np.zeros(self.n)
        v = np.zeros(self.n)
        # rails deflected by the wheel load (linear), axle height for Hertzian penetrations
        # (massless track: the bracket's reference; the rails deflect inside the contact)
        z_rail = (-0.5 * wheelset_load / self.track.vertical_stiffness
                  if self.flexible or self.massless else 0.0)
        try:
            z_w = brentq(lambda z: self._vertical_force(q, v, z, z_rail) - wheelset_load,
                         z_rail + veh.rolling_radius - 0.01, z_rail + veh.rolling_radius,
                         xtol=1e-12)
        except ValueError:
            raise RuntimeError("no static equilibrium of the wheels on the rails within 10 mm "
                               "of penetration") from None
        self._place(q, v, z_w, z_rail, self.speed / veh.rolling_radius)
        self.static_rail_deflection = z_rail
        self.static_axle_height = z_w
        if self.massless and self.track.spin == "quasi_static":
            # the creepages take the quasi-static spin: no torque to balance
            self.evaluate(0.0, q, v)
            self.static_wheel_loads = self.diag[:self.summary_row, wr.D_Q].copy()
            self.static_rail_deflection = float(self.diag[0, wr.D_RAIL_Z])
            return q, v
        # spin at which the creep forces exert no torque about the axle (free rolling)
        try:
            spin = brentq(lambda w: self._spin_torque(q, v, z_w, z_rail, w),
                          0.99 * self.speed / veh.rolling_radius,
                          1.01 * self.speed / veh.rolling_radius, xtol=1e-12)
        except ValueError:
            raise RuntimeError("no free-rolling spin within 1 % of v / r0") from None
        self._place(q, v, z_w, z_rail, spin)
        self.evaluate(0.0, q, v)
        self.static_wheel_loads = self.diag[:self.summary_row, wr.D_Q].copy()
        self.static_rail_deflection = (float(self.diag[0, wr.D_RAIL_Z]) if self.massless
                                       else z_rail)
        self.static_axle_height = z_w
        return q, v

    def _on_straight(self):
        """Whether the whole car stands on straight track without cant (where the steady state
        is a static equilibrium travelling with the car)."""
        a = self.vehicle.semi_wheelbase
        s = np.array([self.s_start - a, self.s_start, self.s_start + a])
        return bool(np.all(self.route.curvature(s) == 0.0)
                    and np.all(self.route.superelevation(s) == 0.0))

    def _steady_state(self, tolerance=1e-11, iterations=8):
        """Refine the initial state into the exact steady state on straight track: Newton's
        method on every coordinate (the wheelsets' spins instead of their cyclic rotation
        angles) until every acceleration of the Exudyn system is below `tolerance` [m/s^2,
        rad/s^2]. The approximate equilibrium of _static_state leaves the longitudinal creep
        drag and the rails' load unbalanced (accelerations up to 5e-3 m/s^2), from which the
        car would settle by about 1e-8 m within the first metres."""
        spins = [10 + 6 * j for j in range(self.wheelsets)]  # their local spin velocities
        if self.massless:        # and the lateral elements' displacements (their velocities)
            spins += list(range(self.track_base, self.n))
        q, v = self.q0.copy(), self.v0.copy()

        def residual(x):
            q[:] = x
            v[spins] = x[spins]
            q[spins] = self.q0[spins]
            return self.accelerations(q, v)

        x = self.q0.copy()
        x[spins] = self.v0[spins]
        r = residual(x)
        for _ in range(iterations):
            if np.max(np.abs(r)) < tolerance:
                break
            step = np.full(self.n, 1e-8)
            step[spins] = 1e-4
            jac = np.empty((self.n, self.n))
            for k in range(self.n):
                xk = x.copy()
                xk[k] += step[k]
                jac[:, k] = (residual(xk) - r) / step[k]
            if self.massless:    # quasi-static spins and the lateral integrals: zero columns
                x = x - np.linalg.lstsq(jac, r, rcond=1e-12)[0]
            else:
                x = x - np.linalg.solve(jac, r)
            r = residual(x)
        if not np.max(np.abs(r)) < 1e3 * tolerance:
            raise RuntimeError(f"no steady state on the straight: accelerations up to "
                               f"{np.max(np.abs(r)):.3g} after Newton's method")
        self.q0, self.v0 = q.copy(), v.copy()
        self._set_initial(self.q0, self.v0)
        self.evaluate(0.0, self.q0, self.v0)
        self.static_wheel_loads = self.diag[:self.summary_row, wr.D_Q].copy()
        if self.massless:
            self.static_rail_deflection = float(self.diag[0, wr.D_RAIL_Z])

    def accelerations(self, q, v):
        """Accelerations of the Exudyn system (contact-object order: global for positions,
        local angular for rotations) in the state q (global positions), v, at t = 0; the
        system's current configuration is left at that state."""
        if self._rhs_solver is None:
            sim = exu.SimulationSettings()
            sim.timeIntegration.solverType = exu.DynamicSolverType.DOPRI5
            sim.solution.file.write = False
            sim.solution.sensors.writePeriod = 1e9
            sim.solution.solverInformationFileName = ""
            self._rhs_solver = exu.MainSolverExplicit()
            self._rhs_solver.InitializeSolver(self.mbs, sim)
            self._rhs_solver.ComputeMassMatrix(self.mbs)
            self._mass = np.asarray(self._rhs_solver.GetSystemMassMatrix())
        self._set_initial(q, v, exu.ConfigurationType.Current)
        self._rhs_solver.ComputeODE2RHS(self.mbs)
        rhs = np.asarray(self._rhs_solver.GetSystemResidual())[:self._mass.shape[0]]
        return np.linalg.solve(self._mass, rhs)[self.index]

    def _set_initial(self, q, v, configuration=exu.ConfigurationType.Initial):
        """Write contact-object coordinates q (global positions) and velocities v into the
        Exudyn system's configuration."""
        sd = self.mbs.systemData
        qs = np.asarray(sd.GetODE2Coordinates(configuration))
        vs = np.asarray(sd.GetODE2Coordinates_t(configuration))
        qs[self.index] = q - self.qref
        vs[self.index] = v
        sd.SetODE2Coordinates(qs.tolist(), configuration)
        sd.SetODE2Coordinates_t(vs.tolist(), configuration)

    def _vertical_force(self, q, v, z_w, z_rail):
        """Contact force along the track normal on the leading wheelset [N]."""
        self._place(q, v, z_w, z_rail, self.speed / self.vehicle.rolling_radius)
        return self._contact_forces(q, v)[8]

    def _spin_torque(self, q, v, z_w, z_rail, spin):
        """Creep torque about the leading wheelset's axle [N m] at the given spin [rad/s]."""
        self._place(q, v, z_w, z_rail, spin)
        return self._contact_forces(q, v)[10]

    def _contact_forces(self, q, v):
        """The contact object's forces at t = 0 without the compiled suspension's (the static
        state balances the wheel loads against the contact alone)."""
        p = self.parameters
        suspension, p[wr.P_SUSPENSION] = p[wr.P_SUSPENSION], 0.0
        try:
            return self.evaluate(0.0, q, v)
        finally:
            p[wr.P_SUSPENSION] = suspension

    def _place(self, q, v, z_w, z_rail, spin):
        """Bodies on the track frame at their arc lengths: wheelset axles at height z_w, car
        body h_b above them, all carried along the track at the speed (turning with the track
        frame: angular velocity v omega); rails at z_rail."""
        V = self.speed
        for o, x, h, spinning in self._bodies():
            f = self._track_frame(self.s_start + x)
            R, omega = f.rotation[0], f.omega[0]
            height = z_w + h
            q[o:o + 3] = f.position[0] + height * R[:, 2]
            q[o + 3:o + 6] = _rotation_vector(R)
            v[o:o + 3] = V * (f.d_position[0] + height * R @ np.cross(omega, [0.0, 0.0, 1.0]))
            v[o + 3:o + 6] = V * omega + (np.array([0.0, spin, 0.0]) if spinning else 0.0)
        if self.flexible:
            q[self.track_base:] = [z_rail, z_rail, 0.0] * self.wheelsets
            v[self.track_base:] = 0.0
        elif self.massless:
            q[self.track_base:] = 0.0
            v[self.track_base:] = 0.0

    def _bodies(self):
        """(node offset, longitudinal position from the body's centre [m], height over the axles
        [m], spinning) of the car body, the wheelsets and the bogie frames."""
        veh = self.vehicle
        out = [(0, 0.0, veh.body_height, False)]
        out += [(6 + 6 * j, x, 0.0, True) for j, x in enumerate(veh.wheelset_positions)]
        if veh.bogie is not None:
            ap = veh.bogie.pivot_semi_distance
            out += [(6 * (1 + self.wheelsets + k), x, veh.bogie.frame_height, False)
                    for k, x in enumerate((ap, -ap))]
        return out

    # -- Exudyn system -----------------------------------------------------------------------
    def _build(self):
        veh = self.vehicle
        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        g = [0.0, 0.0, -GRAVITY]
        q0, v0 = self.q0, self.v0
        node_type = exu.NodeType.RotationRotationVector
        gr = exu.graphics
        bx, by, bz = veh.body_size
        body_graphics = [gr.Brick(centerPoint=[0, 0, 0.3], size=[bx, by, bz],
                                  color=gr.color.lightgrey)]
        r0, h = veh.rolling_radius, 0.5 * veh.contact_distance
        ws_graphics = [gr.Cylinder(pAxis=[0, -h - 0.07, 0], vAxis=[0, 2 * h + 0.14, 0],
                                   radius=0.08, color=gr.color.grey),
                       gr.Cylinder(pAxis=[0, h - 0.07, 0], vAxis=[0, 0.14, 0], radius=r0,
                                   color=gr.color.red, nTiles=32),
                       gr.Cylinder(pAxis=[0, -h - 0.07, 0], vAxis=[0, 0.14, 0], radius=r0,
                                   color=gr.color.red, nTiles=32)]
        bf = veh.bogie
        frame_graphics = [gr.Brick(centerPoint=[0, 0, 0], size=[2 * bf.semi_wheelbase + 0.6,
                                                               2.2, 0.3], color=gr.color.blue)
                          ] if bf is not None else []
        items = ([("body", veh.body_mass, veh.body_inertia, body_graphics)]
                 + [(f"wheelset{j + 1}", veh.wheelset_mass, veh.wheelset_inertia, ws_graphics)
                    for j in range(self.wheelsets)]
                 + [(f"bogie{k + 1}", bf.frame_mass, bf.frame_inertia, frame_graphics)
                    for k in range(self.bogies)])
        bodies = []
        for k, (name, mass, inertia, graphics) in enumerate(items):
            o = 6 * k
            A0 = rotation_matrix(q0[o + 3:o + 6])
            bodies.append(mbs.CreateRigidBody(
                name=name,
                inertia=RigidBodyInertia(mass=mass, inertiaTensor=np.diag(inertia)),
                referencePosition=list(q0[o:o + 3]), initialRotationMatrix=A0,
                initialVelocity=list(v0[o:o + 3]),
                initialAngularVelocity=list(A0 @ v0[o + 3:o + 6]),
                gravity=g, nodeType=node_type, graphicsDataList=graphics, returnDict=True))
        self.body_nodes = [b["nodeNumber"] for b in bodies]
        for el in self.elements:
            if el[wr.E_KIND] != wr.KIND_LINEAR:
                continue             # no Exudyn connector has their law: compiled in both paths
            K = np.diag(list(el[wr.E_K:wr.E_K + 3]) + [0.0] * 3)
            D = np.diag(list(el[wr.E_C:wr.E_C + 3]) + [0.0] * 3)
            spring = mbs.CreateRigidBodySpringDamper(
                itemNumbers=[bodies[int(el[wr.E_I]) // 6]["bodyNumber"],
                             bodies[int(el[wr.E_J]) // 6]["bodyNumber"]],
                localPosition0=list(el[wr.E_RI:wr.E_RI + 3]),
                localPosition1=list(el[wr.E_RJ:wr.E_RJ + 3]),
                stiffness=K, damping=D, offset=list(el[wr.E_OFFSET:wr.E_OFFSET + 3]) + [0.0] * 3,
                useGlobalFrame=False, useIntrinsicFormulation=False, drawSize=0.15)
            if self.compiled_suspension:
                mbs.SetObjectParameter(spring, "activeConnector", False)
        nodes = list(self.body_nodes)
        if self.flexible:
            tr = self.track
            w = self.wheelsets
            m = [tr.vertical_mass, tr.vertical_mass, tr.lateral_mass] * w
            k = [tr.vertical_stiffness, tr.vertical_stiffness, tr.lateral_stiffness] * w
            c = [tr.vertical_damping, tr.vertical_damping, tr.lateral_damping] * w
            self.track_node = mbs.AddNode(NodeGenericODE2(
                referenceCoordinates=[0.0] * 3 * w,
                initialCoordinates=list(q0[self.track_base:]),
                initialCoordinates_t=[0.0] * 3 * w, numberOfODE2Coordinates=3 * w))
            mbs.AddObject(ObjectGenericODE2(nodeNumbers=[self.track_node], massMatrix=np.diag(m),
                                            stiffnessMatrix=np.diag(k), dampingMatrix=np.diag(c),
                                            visualization=VObjectGenericODE2(show=False)))
            nodes.append(self.track_node)
        elif self.massless:
            # the lateral elements: unit masses whose velocities are the track's lateral
            # displacements (their rates from the contact's quasi-static balance)
            w = self.wheelsets
            self.track_node = mbs.AddNode(NodeGenericODE2(
                referenceCoordinates=[0.0] * w, initialCoordinates=list(q0[self.track_base:]),
                initialCoordinates_t=list(v0[self.track_base:]), numberOfODE2Coordinates=w))
            mbs.AddObject(ObjectGenericODE2(nodeNumbers=[self.track_node],
                                            massMatrix=np.eye(w),
                                            visualization=VObjectGenericODE2(show=False)))
            nodes.append(self.track_node)
        self.contact_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=nodes, massMatrix=np.zeros((self.n, self.n)),
            forceUserFunction=self._force_user_function,
            visualization=VObjectGenericODE2(show=False)))
        # rails along the route, for the SolutionViewer
        s = np.linspace(0.0, self.route.length, max(2, int(self.route.length) + 1))
        f = self.route.frame(s)
        lines = [gr.Lines(list(map(list, f.position + e * h * f.lateral)), color=gr.color.black)
                 for e in (1.0, -1.0)]
        mbs.AddObject(ObjectGround(visualization=VObjectGround(graphicsData=lines)))
        mbs.Assemble()
        # contact-object coordinate order -> system coordinates
        self.index = np.concatenate([mbs.systemData.GetNodeLTGODE2(n) for n in nodes]).astype(int)
        self.qref = np.zeros(self.n)
        for k in range(len(bodies)):
            self.qref[6 * k:6 * k + 3] = q0[6 * k:6 * k + 3]

    def object_state(self, q_sys, v_sys):
        """Contact-object coordinates (global positions) from system coordinates."""
        return q_sys[self.index] + self.qref, v_sys[self.index]


def track_coordinates(track: TrackParameters) -> int:
    """The track's coordinates per wheelset: the discrete track's rail masses under both wheels
    and its lateral mass (3), the massless track's lateral element (1), none on a rigid one."""
    return 0 if track.rigid else 1 if track.massless else 3


def _element(i, j, ri, rj, stiffness=(0.0,) * 3, damping=(0.0,) * 3, offset=(0.0,) * 3,
             kind=wr.KIND_LINEAR, arg=0.0):
    """One row of the suspension table (wheel_rail.E_*)."""
    return [i, j, *ri, *rj, *stiffness, *damping, *offset, kind, arg]


def suspension_elements(vehicle: VehicleParameters) -> np.ndarray:
    """The suspension table of the vehicle (wheel_rail.E_*), node offsets as in the contact
    object: the primary spring-dampers at the axle boxes (car body or bogie frame to
    wheelset), then per bogie the secondary springs with their dampers, the yaw dampers, the
    anti-roll bar and the lateral bump stop (bogie frame to car body). The vertical offsets
    pre-load the springs with the weight they carry, so the nominal geometry is the static
    one: the car body h_b and the frames h_f over the axles."""
    veh = vehicle
    kz = veh.suspension_stiffness[2]
    b = veh.spring_half_spacing
    rows = []
    if veh.bogie is None:
        offset = (0.0, 0.0, -0.25 * veh.body_mass * GRAVITY / kz)
        for j, x in enumerate(veh.wheelset_positions):
            for y in (b, -b):
                rows.append(_element(0, 6 + 6 * j, (x, y, -veh.body_height), (0.0, y, 0.0),
                                     veh.suspension_stiffness, veh.suspension_damping, offset))
        return np.array(rows, dtype=float).reshape(-1, wr.N_ELEMENT)
    bf, sec = veh.bogie, veh.secondary
    frames = [6 * (1 + veh.wheelsets + k) for k in range(2)]
    offset = (0.0, 0.0, -(0.5 * veh.body_mass + bf.frame_mass) * GRAVITY / (4 * kz))
    for j in range(veh.wheelsets):
        x = bf.semi_wheelbase if j % 2 == 0 else -bf.semi_wheelbase
        for y in (b, -b):
            rows.append(_element(frames[j // 2], 6 + 6 * j, (x, y, -bf.frame_height),
                                 (0.0, y, 0.0), veh.suspension_stiffness,
                                 veh.suspension_damping, offset))
    # secondary elements in the bogie frame's axes (its marker first): the air springs' forces
    # keep their directions when the car body rolls on them, as in the textbooks' sway models
    z_body, z_frame = sec.height - veh.body_height, sec.height - bf.frame_height
    offset = (0.0, 0.0, 0.25 * veh.body_mass * GRAVITY / sec.stiffness[2])
    for frame, x in zip(frames, (bf.pivot_semi_distance, -bf.pivot_semi_distance)):
        for y in (sec.half_spacing, -sec.half_spacing):
            rows.append(_element(frame, 0, (0.0, y, z_frame), (x, y, z_body), sec.stiffness,
                                 sec.damping, offset))
        if sec.yaw_damping > 0:
            for y in (sec.yaw_half_spacing, -sec.yaw_half_spacing):
                rows.append(_element(frame, 0, (0.0, y, z_frame), (x, y, z_body),
                                     damping=(sec.yaw_damping, 0.0, 0.0)))
        if sec.anti_roll > 0:
            rows.append(_element(frame, 0, (0.0, sec.half_spacing, z_frame),
                                 (x, sec.half_spacing, z_body), kind=wr.KIND_ANTI_ROLL,
                                 arg=sec.anti_roll))
        if sec.bump_stiffness > 0:
            rows.append(_element(frame, 0, (0.0, 0.0, z_frame), (x, 0.0, z_body),
                                 stiffness=(0.0, sec.bump_stiffness, 0.0),
                                 kind=wr.KIND_BUMP_STOP, arg=sec.bump_clearance))
    return np.array(rows, dtype=float).reshape(-1, wr.N_ELEMENT)


_TABLES = {}


def contact_tables(vehicle: VehicleParameters) -> ContactTables:
    """The contact kernel's tables for the vehicle's profiles and set-up (built once per
    process and set-up)."""
    key = (vehicle.wheel_profile, vehicle.rail_profile, vehicle.rail_inclination, vehicle.gauge,
           vehicle.flange_back, vehicle.rolling_radius)
    if key not in _TABLES:
        setup = ContactSetup(rail_inclination=vehicle.rail_inclination, gauge=vehicle.gauge,
                             flange_back=vehicle.flange_back,
                             nominal_radius=vehicle.rolling_radius)
        _TABLES[key] = ContactTables(named_profile(vehicle.wheel_profile, "wheel"),
                                     named_profile(vehicle.rail_profile, "rail"), setup)
    return _TABLES[key]


def rotation_matrix(v):
    """Rotation matrix of a rotation vector (3,)."""
    return wr.rotation_vector_matrix(float(v[0]), float(v[1]), float(v[2]))


def _rotation_vector(R):
    """Rotation vector of a rotation matrix (angle < pi)."""
    c = max(-1.0, min(1.0, 0.5 * (np.trace(R) - 1.0)))
    th = math.acos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-8:
        return 0.5 * w
    return th / (2.0 * math.sin(th)) * w
