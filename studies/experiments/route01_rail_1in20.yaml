# Route 1 of Table 2 with vehicle_models/variants/rail_1in20.yaml (docs/results.md, experiments).
extends: ../route01.yaml
vehicle: variants/rail_1in20.yaml
