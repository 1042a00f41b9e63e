# freight_2axle with the rails inclined 1:20 instead of 1:40 (the paper does not name its rail
# inclination). S1002 on 60E1 1:20 has no contact-point jump near the centre (conicity ~0.01
# up to 5 mm), so the car does not hunt in the arc: docs/results.md.
extends: ../freight_2axle.yaml
name: freight_2axle_rail_1in20
contact:
  rail_inclination: "1:20"
