"""The multi-agent environment (PettingZoo ParallelEnv) over the SUMO kernel."""

from sfdpo_sumo.env.driving_env import SumoDrivingEnv

__all__ = ["SumoDrivingEnv"]
