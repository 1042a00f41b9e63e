# Route 3 of Table 2 judged over the band of speeds it will carry, not at one speed: the
# base of its design studies (the TC's length stays that of the route's 87.33 km/h). What the
# settings are and why: docs/design.md.
extends: ../route03.yaml
cases:                 # the band 80-95 km/h
  - {speed_kmh: 80}
  - {speed_kmh: 85}
  - {speed_kmh: 90}
  - {speed_kmh: 95}
objective:
  aggregate: max       # the worst case ...
  relative: true       # ... of value / the initial curve's value in that case: below 1 is
                       # better than the initial curve at every speed of the band
conditions:
  # the wheel rise velocity limit of (4.4), f = 56 mm/s at 87.33 km/h, which set l0: no curve
  # steeper than f / v (Bloss meets it with equality); a shorter steep ramp lowers P_CT's
  # 1 s roll velocity but lifts the wheels faster than the length was chosen for
  max_ramp_slope: 0.0023085
optimizer:
  i_lim: 100           # evaluations (each one simulation per case)
  powell: {xtol: 1.0e-3, ftol: 1.0e-3, initial_step: 0.05}   # above the criteria's noise
