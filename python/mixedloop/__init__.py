"""mixedloop: kinematic and dynamic analysis of mixed-loop robots (serial robots with closed loops).

The C++ library's Model, tasks (Actuation) and Data, its per-step calls and Jacobians, with NumPy
arrays in and out; whole runs as NumPy arrays and pandas DataFrames (run, run_many); sweeps of
many variants on every core (sweep) and on a Dask cluster (dask_sweep).

    import mixedloop as ml
    result = ml.run("data/kulkarni1985/config.json")
    efforts = result.frame("reactions")          # the CSV table as a DataFrame

See the README's "Python" section for the conventions (units, frames, in-place arrays).
"""
from ._core import (  # noqa: F401  (re-exported)
    Actuation,
    Data,
    DrivenMotion,
    DynamicsReport,
    IndeterminateComponents,
    InputError,
    JointType,
    Load,
    LoadList,
    LoopClosureResult,
    MobilityReport,
    Model,
    ModelError,
    MotionList,
    OutputFrame,
    Point,
    PointList,
    PointState,
    ReferenceFrame,
    RunConfig,
    SolverSettings,
    SolveStatus,
    VariableKind,
    analyze_kinematics,
    angular_acceleration,
    angular_velocity,
    check_dynamics,
    check_mobility,
    check_start_mobility,
    compute_driven_jacobian,
    compute_dynamics,
    compute_reaction_freedoms,
    compute_frame_jacobian,
    compute_loop_jacobian,
    compute_point_jacobian,
    compute_tree_frame_jacobian,
    compute_tree_point_jacobian,
    describe_topology,
    format_number,
    load_config,
    load_urdf,
    make_actuation,
    parse_config,
    point_state,
    reset_warm_start,
    set_driven_state,
    solve_loop_acceleration,
    solve_loop_closure,
    solve_loop_velocity,
    static_indeterminacy,
    update_accelerations,
    update_placements,
    update_velocities,
)
from ._dask import dask_sweep  # noqa: F401
from ._results import Outcome, RunResult, SweepResult, Table, concatenate_sweeps  # noqa: F401
from ._runs import NumericalError, expand_parameters, run, run_many, sweep  # noqa: F401

__version__ = "0.1.0"
