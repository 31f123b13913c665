"""frenetix.trajectory_functions for FastFrenet: FillCoordinates and the strategy base classes."""
from . import cost_functions, feasability_functions  # noqa: F401
from .cost_functions import CostStrategy  # noqa: F401
from .feasability_functions import FeasabilityStrategy  # noqa: F401


class TrajectoryStrategy:
    pass


class FillCoordinates(TrajectoryStrategy):
    """Frenet -> Cartesian over `horizon` seconds along `coordinateSystem` (FastFrenet's exact Werling transform;
    `initialOrientation` is accepted: FastFrenet's heading at standstill comes from the reference)."""

    def __init__(self, lowVelocityMode: bool, initialOrientation: float, coordinateSystem, horizon: float):
        self.low_velocity_mode, self.initial_orientation = bool(lowVelocityMode), float(initialOrientation)
        self.coordinate_system, self.horizon = coordinateSystem, float(horizon)


class ComputeInitialState:
    def __init__(self, *args, **kwargs):
        raise NotImplementedError("fastfrenet.frenetix: ComputeInitialState is not supported yet "
                                  "(use fastfrenet.CurvilinearFrame.to_frenet)")
