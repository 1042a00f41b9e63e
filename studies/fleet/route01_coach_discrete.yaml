# The coach alone on the curve of route01.yaml (fleet), on the paper's discrete track
# (flexible_discrete): the check of the fleet study's P_CT, which ran on the massless track
# (docs/fleet.md, section 8):
#   python -m tcsim.study compare studies/fleet/route01_coach_discrete.yaml --curve initial \
#       --curve "optimum:A5=-0.098645432179505;A4=0.2466135804487625;A3=0.002257613034158316" --curve helmert --curve viennese \
#       --speed 120 --speed 140 --speed 160 --workers 2
name: fleet_route01_coach_discrete
extends: ../route01.yaml
description: 'The coach alone on fleet_route01''s curve, on the paper''s discrete
  track: the check of the fleet study''s massless-track P_CT (docs/fleet.md)'
route:
  a_lim: 1.1551
  speed_kmh: 160
  run_out: 15.0
  viennese_cg_height_m: 2.0
vehicle: passenger_coach
track: flexible_discrete
objective:
  criterion: PCT_standing
conditions:
  max_ramp_slope: 0.00126
