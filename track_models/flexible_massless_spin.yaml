# The massless track (flexible_massless.yaml) with the wheelsets' spin integrated with their
# inertia, as on the paper's track, instead of its quasi-static balance: for vehicles whose
# longitudinal creep saturates in two-point contact (the passenger coach at 120 km/h), where the
# quasi-static spin changes the creepages and QF1 (docs/results.md, "The massless track"). The
# spin's relaxation (about 0.3 ms) then holds DOPRI5's step.
name: flexible_massless_spin
type: massless
spin: dynamic
vertical:                            # the rail under each wheel, quasi-static with the contact
  stiffness_kN_per_m: 70000          # k_t (pad spring in series with Hertz)
  damping_kNs_per_m: 200             # c_t (declared; a quasi-static rail has no rate)
lateral:                             # one first-order element under each wheelset
  stiffness_kN_per_m: 25000          # k_ty
  damping_kNs_per_m: 500             # c_ty
