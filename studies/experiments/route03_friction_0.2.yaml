# Route 3 of Table 2 with vehicle_models/variants/friction_0.2.yaml (docs/results.md, experiments).
extends: ../route03.yaml
vehicle: variants/friction_0.2.yaml
