# freight_2axle with a wet-rail friction coefficient 0.2 instead of 0.36 (the paper gives none).
extends: ../freight_2axle.yaml
name: freight_2axle_friction_0.2
contact:
  friction_coefficient: 0.2
