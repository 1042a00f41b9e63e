# freight_2axle on a track gauge of 1440 mm (1435 + 5 mm, widened as in many networks' curves;
# the paper does not give its gauge). The contact-point jump moves out to y = 2.5-3 mm.
extends: ../freight_2axle.yaml
name: freight_2axle_gauge_1440
contact:
  gauge_m: 1.440
