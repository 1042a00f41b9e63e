# Two-axle freight car of average parameters: Zboinski & Woznica, Table 1 (section 3.1).
# Values without a comment are Table 1's. Every other constant says where it comes from.
name: freight_2axle

body:
  mass_kg: 30000                     # m_b
  inertia_kgm2:
    roll: 17500                      # I_xi_b, longitudinal axis
    pitch: 185000                    # I_eta_b, lateral axis
    yaw: 185000                      # I_zeta_b, vertical axis
  height_over_axle_m: 1.04           # h_b, body centre of mass over the wheelset axes (static)
  # Car body graphics only (a box around the centre of mass): a typical 2-axle wagon body.
  graphics_size_m: [12.0, 2.8, 2.2]

wheelset:
  mass_kg: 2400                      # m
  inertia_kgm2:
    roll: 1700                       # I_xi
    spin: 200                        # I_eta
    yaw: 1700                        # I_zeta
  rolling_radius_m: 0.46             # r_t, nominal rolling radius

semi_wheelbase_m: 3.16               # a

primary_suspension:                  # per axle box, three directions (Table 1: k_zz, k_zy, k_zx)
  stiffness_kN_per_m:
    longitudinal: 1000               # k_zz
    lateral: 800                     # k_zy
    vertical: 800                    # k_zx
  damping_kNs_per_m:
    longitudinal: 60                 # c_zz
    lateral: 47                      # c_zy
    vertical: 42                     # c_zx
  # Not in Table 1: lateral distance between the axle-box springs, 2 b = 2.0 m, the usual
  # value of UIC two-axle wagons (journal centres about 2.0 m apart on a 1435 mm gauge axle).
  lateral_spacing_m: 2.0

contact:
  # Not in Table 1: the profiles of the paper's "real non-linear shape", the standard European
  # pair (EN 13715 S1002 wheel on EN 13674-1 60E1 rail, inclined 1:40, gauge 1435 mm,
  # flange-back distance 1360 mm), as in the Manchester contact benchmark.
  wheel_profile: S1002               # a name (S1002) or a profile file (.prw, two columns)
  rail_profile: 60E1                 # a name (60E1, UIC60) or a profile file (.prr, ...)
  rail_inclination: "1:40"           # or "1:20", "1:30", "none"
  # At 1435 mm this pair touches in two points near the centre: equivalent conicity 0.59 at
  # 0.5 mm, 0.22 at 2 mm (tcsim.contact.pair), so the car keeps a small hunting limit cycle even
  # at low speed; 1437 mm gives 0.04 at 0.5 mm.
  gauge_m: 1.435
  flange_back_m: 1.360
  # s0: lateral distance between the running circles, 1.5 m (the paper's cant h over s0; also
  # flange-back distance + 2 x 70 mm to the measuring circles, EN 13715).
  contact_distance_m: 1.5
  # Dry steel on steel: 0.3-0.4 in the literature; 0.36 (midway), benchmark uses 0.3.
  friction_coefficient: 0.36
  # Steel wheels and rails: shear modulus 82 GPa, Poisson's ratio 0.28 (Kalker; CONTACT).
  shear_modulus_GPa: 82.0
  poisson_ratio: 0.28

running_safety:
  # alpha of the track-shift force limit alpha (10 + P0/3) kN (Prud'homme, EN 14363): 0.85 for
  # freight wagons, 1.0 for locomotives and passenger coaches.
  track_shift_alpha: 0.85
service:
  # [chosen] Not in Table 1 (the paper's car is one of average parameters). The paper runs it
  # at up to 130.24 km/h (Table 2, a_lim = 0.6 m/s^2 on R = 1200 m, H = 75 mm), above the
  # 100 km/h (S) and 120 km/h (SS) for which UIC two-axle wagons are cleared; 135 km/h keeps
  # every run of the paper and refuses the car at passenger-train speeds beyond them.
  max_speed_kmh: 135
