# Route 3 of Table 2 with vehicle_models/variants/rail_1in20.yaml (docs/results.md, experiments).
extends: ../route03.yaml
vehicle: variants/rail_1in20.yaml
