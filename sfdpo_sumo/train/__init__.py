"""Training: rollout workers (one SUMO each), the learner loop, checkpoints, trained policies."""
