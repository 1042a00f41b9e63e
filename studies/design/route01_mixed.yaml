# Mixed traffic on Route 1's curve (R 1200 m, H 75 mm): the freight car at both of Table 2's
# speeds for it, 87.33 km/h (a_lim 0) and 130.21 km/h (a_lim 0.6 m/s^2); the TC's length is
# that of the higher speed (Route 2's). Criterion: EN 12299's P_CT for standing passengers.
extends: ../route02.yaml
cases:
  - {speed_kmh: 87.33}
  - {speed_kmh: 130.21}
objective:
  criterion: PCT_standing
  aggregate: max
  relative: true
conditions:
  max_ramp_slope: 0.0015483   # f / v at 130.21 km/h: the rise velocity limit that set l0
optimizer:
  i_lim: 100
  powell: {xtol: 1.0e-3, ftol: 1.0e-3, initial_step: 0.05}
