"""FastFrenet: data-parallel sampling-based Frenet motion planning (FRENETIX) for Python.

The C++ kernel and planner (fastfrenet._core) with numpy at the boundary:

- kernel: ``ReferencePath``, ``CurvilinearFrame``, ``sample`` / ``sample_end_states`` -> ``TrajectoryBatch``,
  ``evaluate`` (backend and precision), results as read-only numpy views of the batch's columns, ``order``,
  ``states``;
- planner: ``read_scenario``, ``load_config``, ``simulate`` (per-cycle callback, Python predictor, Python weight
  adapter), ``evaluate_scenarios`` (many files on threads, the C++ work runs without the GIL).

Bad input raises ``InvalidInput`` (a ``ValueError``) with a message that names the problem.
"""
from ._core import (  # noqa: F401
    CHECKS,
    COST_TERMS,
    POINT_QUANTITIES,
    CartesianState,
    Config,
    CurvilinearFrame,
    EvaluationSettings,
    FrenetState,
    InvalidInput,
    ReferencePath,
    SamplingSettings,
    Scenario,
    SimulationResult,
    TrajectoryBatch,
    best_isa,
    evaluate,
    evaluate_obstacles,
    isa_supported,
    load_config,
    parse_scenario,
    read_scenario,
    reference_workload,
    sample,
    sample_end_states,
    simulate,
)
from .evaluation import evaluate_scenarios  # noqa: F401

__version__ = "0.1.0"
