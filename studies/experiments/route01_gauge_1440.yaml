# Route 1 of Table 2 with vehicle_models/variants/gauge_1440.yaml (docs/results.md, experiments).
extends: ../route01.yaml
vehicle: variants/gauge_1440.yaml
