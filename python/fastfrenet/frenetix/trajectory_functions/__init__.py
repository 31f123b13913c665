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


class ComputeInitialState(TrajectoryStrategy):
    """The Frenet start state of an initial-state TrajectorySample: its Cartesian pose, speed and acceleration, and
    the curvature tan(steeringAngle) / wheelBase, through FastFrenet's exact Cartesian -> Frenet transform
    (CurvilinearFrame.to_frenet). In low-velocity mode d_dot and d_ddot hold the derivatives by arc length (d', d''),
    as the peer's, which is what its sampling matrix takes in that mode."""

    def __init__(self, coordinateSystem, wheelBase: float, steeringAngle: float, lowVelocityMode: bool):
        import math
        import fastfrenet as _ff
        if not (math.isfinite(wheelBase) and wheelBase > 0):
            raise _ff.InvalidInput(f"ComputeInitialState: wheelBase must be > 0, got {wheelBase}")
        if not (math.isfinite(steeringAngle) and abs(steeringAngle) < 0.5 * math.pi):
            raise _ff.InvalidInput(f"ComputeInitialState: steeringAngle must be finite and within +-pi/2, got {steeringAngle}")
        self.coordinate_system, self.wheel_base = coordinateSystem, float(wheelBase)
        self.steering_angle, self.low_velocity_mode = float(steeringAngle), bool(lowVelocityMode)
        self.name = "ComputeInitialState"

    def evaluate_trajectory(self, trajectory):
        import math
        import fastfrenet as _ff
        c = trajectory.cartesian
        kappa = math.tan(self.steering_angle) / self.wheel_base
        f = self.coordinate_system.frame.to_frenet(_ff.CartesianState(x=c.x, y=c.y, heading=c.theta, velocity=c.v,
                                                                      acceleration=c.a, curvature=kappa))
        out = trajectory.curvilinear
        out.s, out.s_dot, out.s_ddot, out.d = f.s, f.s_dot, f.s_ddot, f.d
        out.d_dot, out.d_ddot = (f.d_s, f.d_ss) if self.low_velocity_mode else (f.d_dot, f.d_ddot)
        ref = float(_interp_theta(self.coordinate_system, f.s))
        out.theta = math.remainder(c.theta - ref, 2.0 * math.pi)
        out.is_initialized = True


def _interp_theta(cs, s):
    import numpy as np
    return np.interp(s, cs.ref_pos, np.unwrap(cs.ref_theta))
