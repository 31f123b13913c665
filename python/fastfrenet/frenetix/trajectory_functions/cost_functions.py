"""The peer's cost functions by name and constructor signature. Those that FastFrenet's kernel computes are
evaluated there (with FastFrenet's definitions, docs/math.md); the others raise NotImplementedError naming
themselves when they are constructed, so a planner never runs with a cost silently missing."""


import numpy as np

import fastfrenet as _ff


class CostStrategy:
    term = None  # the kernel's cost term (fastfrenet.COST_TERMS)

    def scale(self, dt: float) -> float:
        """The peer's value of this cost = scale x the kernel's term (1 where they are defined alike)."""
        return 1.0

    def __init__(self, function_name: str, cost_weight: float):
        if not isinstance(function_name, str):
            raise TypeError("function_name must be a str")
        self.function_name, self.cost_weight = function_name, float(cost_weight)


class CalculateAccelerationCost(CostStrategy):
    term = "acceleration"


class CalculateJerkCost(CostStrategy):
    term = "jerk"


class CalculateLateralJerkCost(CostStrategy):
    term = "lateral_jerk"


class CalculateLongitudinalJerkCost(CostStrategy):
    term = "longitudinal_jerk"


class CalculateDistanceToReferencePathCost(CostStrategy):
    term = "distance_to_reference"


class CalculateVelocityOffsetCost(CostStrategy):
    """The velocity offset. The three-argument form (frenetix 0.1.3, what Frenetix-Motion-Planner 2024.1.1 passes,
    its weights tuned to it) is the peer's definition, computed by the kernel (VelocityOffsetForm::
    frenetix_tail_norm): the L2 norm of v - v_des over the last points // 2 points + (v(T) - v_des)^2. With the
    0.4.0 arguments (dT, t_min, limit_to_t_min, norm_order; the peer's L1 or L2 norm over all or the first points,
    without the end term) it is FastFrenet's int_0^T |v - v_des| dt + (v(T) - v_des)^2 (docs/math.md)."""
    term = "velocity_offset"

    def __init__(self, function_name: str, cost_weight: float, desiredSpeed: float, *rest, **kwargs):
        super().__init__(function_name, cost_weight)
        self.desired_speed = float(desiredSpeed)
        known = {"dT", "t_min", "limit_to_t_min", "norm_order"}
        if len(rest) > 4 or set(kwargs) - known:
            unexpected = sorted(set(kwargs) - known)
            raise TypeError(f"CalculateVelocityOffsetCost: unexpected arguments {rest[4:]} {unexpected}")
        self.form = "integral" if (rest or kwargs) else "frenetix_tail_norm"


class CalculateCollisionProbabilityFast(CostStrategy):
    """The peer's collision probability: per predicted obstacle and step i >= 1 (pose predictedPath[i - 1]), the
    Gaussian probability that the obstacle's position lies in the ego rectangle (vehicleLength x vehicleWidth,
    centred on the trajectory point, along its heading), summed. FastFrenet's obstacle stage integrates the same
    probability over time (trapezoid rule; below 3.7e-5 per obstacle and point, obstacle_terms.hpp); the facade
    reports that integral / dt, which is the peer's sum except that the last point counts half. Only the frenetix
    0.1.3 form (five arguments, what Frenetix-Motion-Planner 2024.1.1 passes) is supported: the 0.4.0 form with
    wheelbase_rear and off_center_weight evaluates five obstacle points x 1e3, another quantity."""
    term = "collision_probability"

    def __init__(self, function_name: str, cost_weight: float, predictions: dict, vehicleLength: float,
                 vehicleWidth: float, *rest, **kwargs):
        super().__init__(function_name, cost_weight)
        if rest or kwargs:
            raise NotImplementedError("fastfrenet.frenetix: CalculateCollisionProbabilityFast with wheelbase_rear and "
                                      "off_center_weight (the frenetix 0.4.0 form) is not supported; the five-argument "
                                      "form (0.1.3) is")
        self.length, self.width = float(vehicleLength), float(vehicleWidth)
        if not (np.isfinite(self.length) and self.length > 0 and np.isfinite(self.width) and self.width > 0):
            raise _ff.InvalidInput(f"CalculateCollisionProbabilityFast: vehicle length and width must be finite and "
                                   f"> 0, got {vehicleLength}, {vehicleWidth}")
        self.ids = [int(k) for k in predictions]
        longest = max((len(p.predictedPath) for p in predictions.values()), default=0)
        poses = np.full((len(self.ids), longest, 5), np.nan)
        for o, p in enumerate(predictions.values()):
            for i, pose in enumerate(p.predictedPath):
                c = pose.covariance
                poses[o, i] = (pose.position[0], pose.position[1], c[0, 0], 0.5 * (c[0, 1] + c[1, 0]), c[1, 1])
        self._poses = poses  # pose i is the obstacle at trajectory point i + 1

    def scale(self, dt: float) -> float:
        return 1.0 / dt

    def predictions_on_grid(self, points: int) -> np.ndarray:
        """(obstacles, points, 5) for fastfrenet.evaluate_obstacles; point 0 has no prediction (the peer starts
        at 1)."""
        grid = np.full((len(self.ids), points, 5), np.nan)
        n = min(points - 1, self._poses.shape[1])
        grid[:, 1:1 + n] = self._poses[:, :n]
        return grid


def _unsupported(name):
    def init(self, *args, **kwargs):
        raise NotImplementedError(f"fastfrenet.frenetix: the cost function {name} is not supported yet "
                                  "(supported: acceleration, jerk, lateral and longitudinal jerk, velocity offset, "
                                  "distance to the reference path, collision probability)")
    return type(name, (CostStrategy,), {"__init__": init})


for _name in ["CalculateCollisionProbabilityMahalanobis",
              "CalculateDistanceToObstacleCost", "CalculateLaneCenterOffsetCost", "CalculateLateralAccelerationCost",
              "CalculateLateralVelocityCost", "CalculateLongitudinalAccelerationCost",
              "CalculateLongitudinalVelocityCost", "CalculateNegativeAccelerationCost",
              "CalculateNegativeOrientationOffsetCost", "CalculateNegativeVelocityOffsetCost",
              "CalculateOrientationOffsetCost", "CalculatePositiveAccelerationCost",
              "CalculatePositiveOrientationOffsetCost", "CalculatePositiveVelocityOffsetCost",
              "CalculateSteeringAngleCost", "CalculateSteeringRateCost", "CalculateYawCost"]:
    globals()[_name] = _unsupported(_name)
