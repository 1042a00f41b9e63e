# Passenger coach on two bogies: vehicle 1 of the Manchester Benchmarks for rail vehicle
# simulation (S. Iwnicki, "Manchester benchmarks for rail vehicle simulation", Vehicle System
# Dynamics 30 (1998) 295-313; the results in VSD 31 supplement, 1999).
# Sources of the values, marked per line:
#   [MB]  the benchmark's parameter table as reproduced, with the paper cited, in the TTB-2D
#         train-track-bridge toolbox (github.com/DanielCanteroNTNU/TTB-2D,
#         TrainProp_Manchester_BenchMark.m, which halves the 3-D values for its 2-D model);
#   [MB*] the benchmark's value as quoted in the literature on it; the paper itself could not
#         be read here, so these are to be checked against its table;
#   [chosen] not in the sources read here: chosen, with the reason.
name: passenger_coach

body:
  mass_kg: 32000                     # [MB]
  inertia_kgm2:
    roll: 56800                      # [MB*]
    pitch: 1970000                   # [MB]
    yaw: 1970000                     # [MB*] (the benchmark gives pitch = yaw)
  # [MB*] centre of mass 2.0 m over the rail, 1.54 m over the axles of 0.46 m radius
  height_over_axle_m: 1.54
  # [chosen] viewer graphics only: a 23 m coach body
  graphics_size_m: [23.0, 2.8, 2.6]

wheelset:
  mass_kg: 1813                      # [MB]
  inertia_kgm2:
    roll: 1120                       # [MB*]
    spin: 112                        # [MB*]
    yaw: 1120                        # [MB*]
  rolling_radius_m: 0.46             # [MB*] nominal wheel radius 0.46 m

bogies:
  frame_mass_kg: 2615                # [MB]
  frame_inertia_kgm2:
    roll: 1722                       # [MB*]
    pitch: 1476                      # [MB]
    yaw: 3067                        # [MB*]
  # [MB*] bogie frame centre of mass 0.6 m over the rail: 0.14 m over the axles
  frame_height_over_axle_m: 0.14
  pivot_semi_distance_m: 9.5         # [MB] bogie centres 19 m apart
  semi_wheelbase_m: 1.28             # [MB] bogie wheelbase 2.56 m

primary_suspension:                  # per axle box, between bogie frame and wheelset
  stiffness_kN_per_m:
    longitudinal: 31391              # [MB*]
    lateral: 3884                    # [MB*]
    vertical: 1200                   # [MB] (1220 in some quotations)
  damping_kNs_per_m:
    # [chosen] the benchmark's primary has vertical dampers only; 1 kN s/m longitudinally and
    # laterally stands for the rubber bushes' own damping (1 % of critical and less)
    longitudinal: 1
    lateral: 1
    vertical: 4                      # [MB] primary vertical damper
  # [MB*] axle-box springs 2.0 m apart (standard-gauge journals)
  lateral_spacing_m: 2.0

secondary_suspension:                # per bogie side, between car body and bogie frame
  stiffness_kN_per_m:
    longitudinal: 160                # [MB*] air spring shear
    lateral: 160                     # [MB*] air spring shear
    vertical: 430                    # [MB]
  damping_kNs_per_m:
    # [chosen] no longitudinal damper in the benchmark; 1 kN s/m for the air spring's own
    longitudinal: 1
    lateral: 32.5                    # [MB*] secondary lateral damper, one per bogie side
    vertical: 20                     # [MB] secondary vertical damper
  lateral_spacing_m: 2.0             # [MB*] air springs 2.0 m apart
  # [chosen] air springs acting 0.8 m over the rail (0.34 m over the axles): the usual height
  # of an air-spring seat on a passenger bogie
  height_over_axle_m: 0.34
  yaw_damper:
    # [chosen] the benchmark's vehicle 1 has no yaw dampers: none here either (the key is for
    # vehicles that have them)
    damping_kNs_per_m: 0.0
    lateral_spacing_m: 2.5
  # [MB*] anti-roll bar 2500 kN m/rad per bogie
  anti_roll_bar_kNm_per_rad: 2500
  bump_stop:
    clearance_m: 0.025               # [MB*] lateral bump stop clearance 25 mm
    stiffness_kN_per_m: 2000         # [chosen] a stiff rubber stop (linear beyond clearance)

contact:
  # The benchmark's own profiles are P8 wheel on BS113A rail (1:20); here S1002 / 60E1 1:40,
  # the freight car's pair, so that both vehicles run on the same contact model.
  wheel_profile: S1002
  rail_profile: 60E1
  rail_inclination: "1:40"
  gauge_m: 1.435
  flange_back_m: 1.360
  contact_distance_m: 1.5            # flange-back + 2 x 70 mm (EN 13715), the route's s0
  friction_coefficient: 0.36         # [chosen] as the freight car (dry steel)
  shear_modulus_GPa: 82.0            # steel (Kalker)
  poisson_ratio: 0.28

running_safety:
  # EN 14363: alpha = 1.0 for passenger coaches (0.85 is for freight wagons)
  track_shift_alpha: 1.0
service:
  # [MB*] the benchmark runs vehicle 1 at up to 55 m/s (198 km/h) on its straight track case
  max_speed_kmh: 198
