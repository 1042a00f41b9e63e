# Route 3 of Table 2 with vehicle_models/variants/gauge_1440.yaml (docs/results.md, experiments).
extends: ../route03.yaml
vehicle: variants/gauge_1440.yaml
