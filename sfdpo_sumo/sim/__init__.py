"""The simulator layer: the only code that talks to SUMO (libsumo in-process, or TraCI)."""

from sfdpo_sumo.sim.kernel import StepEvents, SumoKernel, VehicleState

__all__ = ["SumoKernel", "VehicleState", "StepEvents"]
