# The massless track (flexible_massless.yaml) with the rail's vertical damper c_t acting at the
# quasi-static rail's rate: it damps the wheelsets' bounce on the pad springs, which on the
# undamped massless rail grows in the passenger coach's two-point contact at 120 km/h on
# Route 1 (docs/results.md, "The coach's bounce on the massless track").
name: flexible_massless_damped
type: massless
rail_damper: reduced
vertical:                            # the rail under each wheel, quasi-static with the contact
  stiffness_kN_per_m: 70000          # k_t (pad spring in series with Hertz)
  damping_kNs_per_m: 200             # c_t at the rail's quasi-static rate
lateral:                             # one first-order element under each wheelset
  stiffness_kN_per_m: 25000          # k_ty
  damping_kNs_per_m: 500             # c_ty
