# Route 3 of Table 2 on the rigid track (rails fixed to the ground; docs/results.md, experiments).
extends: ../route03.yaml
track: rigid.yaml
