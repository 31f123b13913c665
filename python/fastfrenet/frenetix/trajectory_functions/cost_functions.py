"""The peer's cost functions by name and constructor signature. Those that FastFrenet's kernel computes are
evaluated there (with FastFrenet's definitions, docs/math.md); the others raise NotImplementedError naming
themselves when they are constructed, so a planner never runs with a cost silently missing."""


class CostStrategy:
    term = None  # the kernel's cost term (fastfrenet.COST_TERMS)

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
    """FastFrenet's velocity offset: int_0^T |v - v_des| dt + (v(T) - v_des)^2 (the peer's dT, t_min,
    limit_to_t_min and norm_order are accepted; only norm_order 1 over the whole horizon is FastFrenet's)."""
    term = "velocity_offset"

    def __init__(self, function_name: str, cost_weight: float, desiredSpeed: float, dT: float = 0.1,
                 t_min: float = 0.0, limit_to_t_min: bool = False, norm_order: int = 1):
        super().__init__(function_name, cost_weight)
        self.desired_speed = float(desiredSpeed)


def _unsupported(name):
    def init(self, *args, **kwargs):
        raise NotImplementedError(f"fastfrenet.frenetix: the cost function {name} is not supported yet "
                                  "(supported: acceleration, jerk, lateral and longitudinal jerk, velocity offset, "
                                  "distance to the reference path)")
    return type(name, (CostStrategy,), {"__init__": init})


for _name in ["CalculateCollisionProbabilityFast", "CalculateCollisionProbabilityMahalanobis",
              "CalculateDistanceToObstacleCost", "CalculateLaneCenterOffsetCost", "CalculateLateralAccelerationCost",
              "CalculateLateralVelocityCost", "CalculateLongitudinalAccelerationCost",
              "CalculateLongitudinalVelocityCost", "CalculateNegativeAccelerationCost",
              "CalculateNegativeOrientationOffsetCost", "CalculateNegativeVelocityOffsetCost",
              "CalculateOrientationOffsetCost", "CalculatePositiveAccelerationCost",
              "CalculatePositiveOrientationOffsetCost", "CalculatePositiveVelocityOffsetCost",
              "CalculateSteeringAngleCost", "CalculateSteeringRateCost", "CalculateYawCost"]:
    globals()[_name] = _unsupported(_name)
