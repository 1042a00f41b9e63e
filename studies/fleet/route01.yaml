# Fleet design on Route 1's curve (R = 1200 m, H = 75 mm): the passenger coach at 120-160 km/h
# (cant deficiency 67-177 mm) and the freight car at 60-90 km/h (cant excess 40 mm at 60 km/h,
# balanced at 87 km/h) on the same transition. The TC's length is that of the fastest train:
# (4.4)-(4.5) at 160 km/h (the route's a_lim is the unbalanced acceleration of that speed).
# The aggregate: the worst P_CT (standing) of the coach's cases relative to Bloss; the freight
# car's cases have no criterion, only their EN 14363 running safety as conditions. The coach's
# safety is in the tables but no condition (docs/fleet.md: its leading wheelset's oscillation
# in the arc at 120 km/h).
#   python -m tcsim.study run studies/fleet/route01.yaml --workers 2 --out output/fleet/route01
name: fleet_route01
extends: ../route01.yaml
description: Fleet on Route 1's curve, coach 120-160 km/h (P_CT) and freight car 60-90 km/h (safety)
route:
  a_lim: 1.1551          # the speed formula's 160 km/h: l0 of (4.4)-(4.5) for the fastest train
  speed_kmh: 160
  run_out: 15.0          # the coach's leading wheelset runs 10.78 m ahead of its centre
  viennese_cg_height_m: 2.0   # the coach's car body (1.54 m over the axles of 0.46 m radius)
vehicle: freight_2axle
# the massless variant of the paper's track (its stiffness and damping), the design studies'
# track: a third to a half of the discrete track's cost (README)
track: flexible_massless
cases:
  - {name: coach120, vehicle: passenger_coach, speed_kmh: 120}
  - {name: coach140, vehicle: passenger_coach, speed_kmh: 140}
  - {name: coach160, vehicle: passenger_coach, speed_kmh: 160}
  - {name: freight60, speed_kmh: 60, criterion: none, safety: true}
  - {name: freight90, speed_kmh: 90, criterion: none, safety: true}
objective:
  criterion: PCT_standing
  aggregate: max
  relative: true
conditions:
  max_ramp_slope: 0.00126     # f / v at 160 km/h: the wheel rise velocity limit that set l0
band_curves: [clothoid, cosine, sine, helmert, viennese]   # Bloss is the initial curve
optimizer:
  i_lim: 24                   # evaluations (5 simulations each): the budget of docs/fleet.md
  powell: {xtol: 1.0e-3, ftol: 1.0e-3, initial_step: 0.05}
