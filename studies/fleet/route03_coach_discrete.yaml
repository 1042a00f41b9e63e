# The coach alone on the curve of route03.yaml (fleet), on the paper's discrete track
# (flexible_discrete): the check of the fleet study's P_CT, which ran on the massless track
# (docs/fleet.md, section 8):
#   python -m tcsim.study compare studies/fleet/route03_coach_discrete.yaml --curve initial \
#       --curve "optimum:A5=0.004576158779817238;A4=-0.011635462507028382;A3=0.17468372908133264" --curve helmert --curve viennese \
#       --speed 120 --speed 140 --speed 160 --workers 2
name: fleet_route03_coach_discrete
extends: ../route03.yaml
description: 'The coach alone on fleet_route03''s curve, on the paper''s discrete
  track: the check of the fleet study''s massless-track P_CT (docs/fleet.md)'
route:
  a_lim: 0.6931
  speed_kmh: 160
  run_out: 15.0
  viennese_cg_height_m: 2.0
vehicle: passenger_coach
track: flexible_discrete
objective:
  criterion: PCT_standing
conditions:
  max_ramp_slope: 0.00126
