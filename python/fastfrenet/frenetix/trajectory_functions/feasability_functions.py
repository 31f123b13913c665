"""The peer's feasibility functions by name and constructor signature; FastFrenet's fused kernel evaluates them
(kernels/feasibility.hpp). Each names the kernel check it switches on and the limit it sets."""
import math


class FeasabilityStrategy:
    name = ""
    check = None  # the kernel's check (fastfrenet.CHECKS), None: nothing to check

    def apply(self, settings):  # sets the kernel limit this function stands for
        pass


class CheckAccelerationConstraint(FeasabilityStrategy):
    name, check = "Acceleration Constraint", "acceleration"

    def __init__(self, switchingVelocity: float, maxAcceleration: float, wholeTrajectory: bool):
        self.switching_velocity, self.max_acceleration, self.whole = switchingVelocity, maxAcceleration, wholeTrajectory

    def apply(self, settings):
        settings.a_max, settings.v_switch = self.max_acceleration, self.switching_velocity


class CheckCurvatureConstraint(FeasabilityStrategy):
    name, check = "Curvature Constraint", "curvature"

    def __init__(self, deltaMax: float, wheelbase: float, wholeTrajectory: bool):
        self.delta_max, self.wheelbase, self.whole = deltaMax, wheelbase, wholeTrajectory

    def apply(self, settings):
        settings.kappa_max = math.tan(self.delta_max) / self.wheelbase


class CheckCurvatureRateConstraint(FeasabilityStrategy):
    name, check = "Curvature Rate Constraint", "curvature_rate"

    def __init__(self, wheelbase: float, velocityDeltaMax: float, wholeTrajectory: bool):
        self.wheelbase, self.velocity_delta_max, self.whole = wheelbase, velocityDeltaMax, wholeTrajectory

    def apply(self, settings):
        settings.kappa_dot_max = self.velocity_delta_max / self.wheelbase  # at zero curvature, as the peer


class CheckYawRateConstraint(FeasabilityStrategy):
    name, check = "Yaw rate Constraint", "yaw_rate"

    def __init__(self, deltaMax: float, wheelbase: float, wholeTrajectory: bool):
        self.delta_max, self.wheelbase, self.whole = deltaMax, wheelbase, wholeTrajectory

    def apply(self, settings):
        settings.kappa_max = math.tan(self.delta_max) / self.wheelbase


class CheckVelocityConstraint(FeasabilityStrategy):
    """The peer's core accepts it and checks nothing ("not implemented yet"); so does the facade."""
    name, check = "Velocity Constraint", None

    def __init__(self, wholeTrajectory: bool):
        self.whole = wholeTrajectory
