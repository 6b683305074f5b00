"""whirl: non-linear stability analysis of friction-induced vibration (brake squeal).

The method of Sinou, Thouverez & Jezequel (J. Sound Vib., 2004) end to end, from
the C++ library with numpy in and out:

    >>> import whirl
    >>> brake = whirl.load_model("brake-sinou2004")
    >>> h = whirl.hopf(brake)                      # the Hopf point in mu
    >>> c = whirl.limit_cycle(brake, mu_factor=1.1)
    >>> c.half_peak_to_peak, c.frequency_hz        # numpy array over c.dof_names, Hz
    >>> c.to_dict()                                # exactly `whirl limit-cycle --json`

One function per command of the `whirl` command line (equilibrium, eigen, sweep,
hopf, map, simulate, limit_cycle, branch, study, report), with its options as
keyword arguments of the same names (dashes to underscores; `from_` for --from)
and defaults. Models: load_model(), model_from_dict(), Model.from_toml(),
Model.with_parameters(). Errors: ValueError for invalid input (the CLI's message),
NotFoundError and NotConvergedError for a failed status (the result is in the
exception's `result`), AccuracyWarning for what the CLI prints as a warning. The
GIL is released while the library computes; commands with a `progress` keyword
call it as they go, those with the linear path's keywords call `stage` with the
text of each long stage of a sparse run, and Ctrl-C stops them.
"""
import inspect as _inspect

from . import _whirl
from ._toml import dumps as _dumps
from ._whirl import (
    DEFAULT_MODEL,
    AccuracyWarning,
    Bifurcation,
    BranchCheck,
    BranchPoint,
    BranchResult,
    Dof,
    EquilibriumResult,
    HopfResult,
    LimitCycleDiagnostics,
    LimitCycleResult,
    LyapunovCoefficient,
    MechanicalSystem,
    Mode,
    Model,
    NotConvergedError,
    NotFoundError,
    Parameter,
    ReportResult,
    ReportStage,
    ResonanceWarning,
    SimulationResult,
    StabilityMap,
    StabilityResult,
    StudyPoint,
    StudyResult,
    SweepResult,
    WhirlError,
    __version__,
    load_model,
    model_search_path,
)


def model_from_dict(definition, origin=None):
    """A Model from a dict with the structure of a model file (TOML), e.g.

        whirl.model_from_dict({
            "dofs": [{"name": "x1", "inertia": "m", "unit": "m", "description": "mass 1"}, ...],
            "parameters": {"m": {"value": 1.0, "unit": "kg", "description": "mass"}, ...},
            "block": [{"dofs": ["x1", "x2"], "stiffness": [[1.0, "-mu * kc"], ["kc", 1.5]]}],
            ...})

    The dict is written as TOML text and read by the library's model reader, so the
    model equals the one read from the equivalent file (its model_hash is that of
    the generated text, Model.from_toml(whirl.model_to_toml(definition))). `origin`
    names it in error messages (default: "<dict NAME>", NAME from [model] name).
    ValueError for an invalid model, TypeError for a value TOML cannot hold.
    """
    if origin is None:
        name = definition.get("model", {}).get("name", "model") if isinstance(definition, dict) else "model"
        origin = f"<dict {name}>"
    return Model.from_toml(_dumps(definition), origin)


def model_to_toml(definition):
    """The TOML text model_from_dict() reads for `definition` (a dict with a model file's structure)."""
    return _dumps(definition)


def _command(name, core, keywords, has_progress, has_stage):
    """The public function `name`: the C++ command `core` with the signature of its keywords."""

    def command(model=DEFAULT_MODEL, **options):
        return core(model, **options)

    kw = _inspect.Parameter.KEYWORD_ONLY
    parameters = [_inspect.Parameter("model", _inspect.Parameter.POSITIONAL_OR_KEYWORD, default=DEFAULT_MODEL)]
    for keyword, default, _type, _unit, _help, required in keywords:
        parameters.append(_inspect.Parameter(keyword, kw, default=_inspect.Parameter.empty if required else default))
    if has_progress:
        parameters.append(_inspect.Parameter("progress", kw, default=None))
    if has_stage:
        parameters.append(_inspect.Parameter("stage", kw, default=None))
    parameters.append(_inspect.Parameter("raise_on_failure", kw, default=True))
    command.__name__ = command.__qualname__ = name
    command.__module__ = __name__
    command.__doc__ = core.__doc__
    command.__signature__ = _inspect.Signature(parameters)
    return command


for _name, (_core, _keywords, _has_progress, _has_stage) in _whirl._commands.items():
    globals()[_name] = _command(_name, _core, _keywords, _has_progress, _has_stage)
del _name, _core, _keywords, _has_progress, _has_stage

for _class in (Bifurcation, BranchCheck, BranchPoint, BranchResult, Dof, EquilibriumResult, HopfResult,
               LimitCycleDiagnostics, LimitCycleResult, LyapunovCoefficient, MechanicalSystem, Mode, Model, Parameter,
               ReportResult, ReportStage, ResonanceWarning, SimulationResult, StabilityMap, StabilityResult, StudyPoint,
               StudyResult, SweepResult):
    _class.__module__ = __name__  # shown as whirl.HopfResult, not whirl._whirl.HopfResult
del _class

COMMANDS = tuple(_whirl._commands)
"""The names of the command functions, in the order of the CLI's help."""

__all__ = [
    "__version__", "COMMANDS", "DEFAULT_MODEL", "Model", "load_model", "model_from_dict", "model_to_toml", "model_search_path",
    "WhirlError", "NotFoundError", "NotConvergedError", "AccuracyWarning", *COMMANDS,
]
