"""crushlab from Python: cases, in-process runs of the CLI's commands, results as NumPy arrays,
and the engine itself (Simulation: spheres, walls, bonds, clumps, servo walls, or a scene case with
Simulation.from_case; a callback every N steps; the state as NumPy views; contact, wall-contact and
bond lists with their forces as results.Table copies).

    PYTHONPATH=build/python /usr/bin/python3 -c "import crushlab; print(crushlab.build)"

The runs are the CLI's commands (cli/commands.hpp) in this process: the same option checks,
case readers, messages and results folders. See docs/python.md.
"""
import os as _os

# libgomp reads its wait policy once, when it is loaded: waiting threads that spin take the core
# from the thread with work on a loaded machine (the CLI sets the same before it starts).
_os.environ.setdefault("OMP_WAIT_POLICY", "passive")

try:
    from . import _crushlab
except ImportError as _e:  # pragma: no cover
    raise ImportError(f"crushlab: the C++ module _crushlab is not built ({_e}); build the project with "
                      "pybind11-dev installed (docs/python.md)") from _e

from .case import Case, toml_text, toml_value  # noqa: E402
from . import results  # noqa: E402

CaseError = _crushlab.CaseError
OutputError = _crushlab.OutputError
RunFailed = _crushlab.RunFailed
#: the DEM engine scripted from Python (python/simulation.cpp; docs/python.md, Simulation)
Simulation = _crushlab.Simulation
Wall = _crushlab.Wall

__version__ = _crushlab.version()
#: what `crushlab version` prints: version, git state, compiler, flags, SIMD target
build = _crushlab.build()
build_info = _crushlab.build_info()

__all__ = ["Case", "CaseError", "OutputError", "RunFailed", "Simulation", "Wall", "results", "crush", "oedometer", "study", "calibrate",
           "bridge", "generate", "scene", "oedometer_report", "size_effect", "command", "keys", "check"]


def _option_args(options):
    """Keyword options as CLI options: tests=8 -> --tests 8, load_steps=2 -> --load-steps 2,
    overwrite=True -> --overwrite (False/None: left out), points=[2, 6] -> --points 2,6."""
    args = []
    for name, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + name.replace("_", "-")
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            args += [flag, ",".join(str(v) for v in value)]
        else:
            args += [flag, _os.fspath(value) if isinstance(value, _os.PathLike) else str(value)]
    return args


def command(name, *positional, progress=None, **options):
    """Runs ``crushlab <name> <positional...> <options...>`` in this process.

    Options are the command's CLI options as keywords (see _option_args); the CLI refuses one the
    command does not take, with its message (CaseError). `progress` is called with a dict
    {kind, done, total, text, elapsed_s, eta_s} at every progress event: a finished test of a
    crushing series ("test"), a checkpoint written ("checkpoint": oedometer load steps, scene
    runs, crushing tests), a finished variant of a study ("variant"); it runs on the run's
    thread. If it raises, the run stops as on Ctrl-C and the exception is raised here.

    Ctrl-C (KeyboardInterrupt) stops the run at its next safe point (a checkpoint, a record
    sample of a crushing test, the study's queue): the checkpoint folder <output>.checkpoint
    stays and the same call with resume=True continues. Returns the results folder written
    (results.open of it), or None for commands that write none.
    """
    args = [name]
    for p in positional:
        args += p.cli_args() if isinstance(p, Case) else [_os.fspath(p)]
    folder = _crushlab.run(args + _option_args(options), progress)
    return results.open(folder) if folder else None


def _case_command(name, case, progress, options):
    from .case import as_case
    return command(name, as_case(case), progress=progress, **options)


def crush(case, *, tests=None, workers=None, output=None, overwrite=False, resume=False, quiet=False, progress=None):
    """`crushlab crush`: a single-grain crushing series; returns results.CrushSeries."""
    return _case_command("crush", case, progress, dict(tests=tests, workers=workers, output=output,
                                                       overwrite=overwrite, resume=resume, quiet=quiet))


def oedometer(case, *, output=None, overwrite=False, resume=False, threads=None, load_steps=None, quiet=False,
              progress=None):
    """`crushlab oedometer`: the high-pressure oedometer test; returns results.Oedometer."""
    return _case_command("oedometer", case, progress, dict(output=output, overwrite=overwrite, resume=resume,
                                                           threads=threads, load_steps=load_steps, quiet=quiet))


def calibrate(case, *, output=None, overwrite=False, threads=None, quiet=False, progress=None):
    """`crushlab calibrate`: a virtual material test; returns results.Calibration."""
    return _case_command("calibrate", case, progress, dict(output=output, overwrite=overwrite, threads=threads,
                                                           quiet=quiet))


def bridge(case, *, output=None, overwrite=False, resume=False, quiet=False, progress=None):
    """`crushlab bridge`: DEM <-> FEM comparison of a crushing series; returns results.Bridge."""
    return _case_command("bridge", case, progress, dict(output=output, overwrite=overwrite, resume=resume,
                                                        quiet=quiet))


def scene(case, *, output=None, overwrite=False, resume=False, threads=None, quiet=False, progress=None):
    """`crushlab run`: a scene case; returns its results folder (results.Results)."""
    return _case_command("run", case, progress, dict(output=output, overwrite=overwrite, resume=resume,
                                                     threads=threads, quiet=quiet))


def generate(case, *, output=None, overwrite=False, quiet=False, study=None, seeds=None, workers=None):
    """`crushlab generate`: a bonded macrograin (writes a grain file; a study writes a folder)."""
    return _case_command("generate", case, None, dict(output=output, overwrite=overwrite, quiet=quiet, study=study,
                                                      seeds=seeds, workers=workers))


def study(file, *, jobs=None, output=None, resume=False, overwrite=False, quiet=False, progress=None):
    """`crushlab study`: a parameter study file (docs/studies.md); returns results.Study.
    Its variants run as child processes of the crushlab executable (crushlab._crushlab.cli_executable)."""
    r = command("study", file, progress=progress, jobs=jobs, output=output, resume=resume, overwrite=overwrite,
                quiet=quiet)
    if r is None:  # a resumed study writes into its folder in place
        import tomllib
        with open(file, "rb") as f:
            t = tomllib.load(f)
        stem = _os.path.splitext(_os.path.basename(_os.fspath(file)))[0]
        r = results.open(output or t.get("output") or _os.path.join("results", "studies", t.get("name", stem)))
    return r


def oedometer_report(folder, *, points=None, points_stress=None, output=None, overwrite=False):
    """`crushlab oedometer-report`: the analysis of an oedometer results folder (report §5)."""
    return command("oedometer-report", folder, points=points, points_stress=points_stress, output=output,
                   overwrite=overwrite)


def size_effect(folders, *, output, overwrite=False):
    """`crushlab size-effect`: Weibull fits across crushing series and sigma0 ~ D^b."""
    return command("size-effect", *folders, output=output, overwrite=overwrite)


def check(file, **overrides_by_key):
    """`crushlab check <file>`: the line it prints of a valid case; CaseError otherwise."""
    return Case.load(file, **overrides_by_key).check()


def keys(kind):
    """`crushlab keys <kind>`: every key of that case kind as Markdown."""
    return _crushlab.keys(kind)
