"""Command line ``brakesqueal COMMAND ...``: the subcommands of :data:`COMMANDS` (``brakesqueal
--help`` lists them, README "Commands" describes each): run, modes, export-modes, linearize,
cea, qep, limit-cycle, study, energy, rotor-stator, build-fmus, cosim, export-ssp, export-modelica, stop, frf,
update, mistuning-search, speed-study, sweep, identify, fe-modes, disc-brake, disc-brake-stop.

The linear model of ``linearize`` and ``cea`` is eq. (4.18) with the friction coefficient
frozen at ``--mu`` (default mu(V = 1) of the scenario's friction law) plus the disc's rotation
terms at the drive speed; ``--friction-slope`` adds the P0 dmu/dV term of the friction law,
``cea --no-rotation`` drops the rotation terms (eq. 4.18 exactly).

Errors in the input are reported as one line naming the parameter, its value and
what is allowed, with exit status 2 and no traceback.

The subcommands are the table :data:`COMMANDS` (name, help, argument builder, handler);
the handlers are in :mod:`.commands`, :mod:`.analysis` and the study modules. A handler is named, not imported:
its module is imported only when its subcommand runs, so that ``brakesqueal --help`` (and a
bad command line) imports neither numpy nor scipy, matplotlib or fmpy
(``tests/test_cli.py``, ``benchmarks/bench_cli_startup.py``).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from dataclasses import dataclass
from typing import Callable

from ..errors import BrakeSquealError

__all__ = ["main", "parser", "Command", "COMMANDS"]


# --------------------------------------------------------------------------------------
# the command table: name, help, argument builder, handler
# --------------------------------------------------------------------------------------
def _file_out(p, out_help: str | None = None) -> None:
    p.add_argument("file")
    if out_help is None:
        p.add_argument("--out", required=True)
    else:
        p.add_argument("--out", required=True, help=out_help)


def _quiet(p, what: str) -> None:
    p.add_argument("--quiet", action="store_true", help=what)


def _linear_options(p) -> None:
    p.add_argument("--mu", help="friction coefficient (default: mu(V=1) of the friction law)")
    p.add_argument("--friction-slope", action="store_true", help="include the P0 dmu/dV term")


def _fmu_folder(p) -> None:
    p.add_argument(
        "--fmu-dir",
        "--fmus",
        dest="fmus",
        default=None,
        help="FMU folder (default: the checkout's fmus/, else the user cache; built there if stale)",
    )


def _args_run(p) -> None:
    _file_out(p, "output folder")
    _quiet(p, "no progress bar")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted exponential-solver run from the checkpoint in --out",
    )


def _args_limit_cycle(p) -> None:
    _file_out(p, "output folder")
    p.add_argument(
        "--continue",
        dest="parameter",
        default=None,
        help="continue the branch in this parameter: mu_d, speed_rpm, k_n, static_load, inclination_deg",
    )
    p.add_argument(
        "--range", nargs=2, type=float, default=None, metavar=("LO", "HI"), help="parameter bounds of the continuation"
    )
    p.add_argument("--harmonics", type=int, default=8, help="first level of the harmonics' convergence check")
    p.add_argument("--no-compare", action="store_true", help="skip the time integration used as the reference")


def _args_speed_study(p) -> None:
    _file_out(p, "output folder (one run folder per speed, the table and the figure)")
    _quiet(p, "no progress bars")


def _args_modes(p) -> None:
    p.add_argument("file")
    p.add_argument("--json", action="store_true")


def _args_linearize(p) -> None:
    _file_out(p, "output file, .mat (MATLAB) or .npz (NumPy)")
    _linear_options(p)


def _args_cea(p) -> None:
    p.add_argument("file")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    _linear_options(p)
    p.add_argument("--no-rotation", action="store_true", help="drop the disc rotation terms: eq. (4.18) exactly")


def _args_qep(p) -> None:
    p.add_argument(
        "file",
        help=".mat (v5 or v7.3), .npz or a folder of .mtx files holding M and any of D1, DR, DG, "
        "K1, KR, KGEO, KW (D, K for D1, K1)",
    )
    p.add_argument("--out", required=True, help="output folder (qep.json, modes.csv, stability_map.png)")
    p.add_argument("--speed", type=float, help="disc speed W [rad/s] (default: the exported model's own speed)")
    p.add_argument("--speed-range", type=float, nargs=3, metavar=("W0", "W1", "N"), help="N speeds from W0 to W1")
    p.add_argument("--band", type=float, nargs=2, metavar=("F0", "F1"), help="frequency band [Hz]")
    p.add_argument("--method", default="auto", help="auto (dense up to 600 DOFs, else band), dense, band, projection")
    p.add_argument("--modes", type=int, help="projection: number of undamped modes of (K1, M)")
    p.add_argument("--zeta-max", type=float, default=0.1, help="band: largest |damping ratio| (default 0.1)")
    p.add_argument("--nev", type=int, default=24, help="band: eigenvalues per shift (default 24)")
    p.add_argument("--no-mass-check", action="store_true", help="accept a non-symmetric / indefinite / singular M")
    p.add_argument("--json", action="store_true", help="print the report as JSON")


def _args_study(p) -> None:
    _file_out(p, "output folder (written atomically)")
    _quiet(p, "no progress lines")


def _args_energy(p) -> None:
    p.add_argument("file")
    p.add_argument(
        "--frequency",
        required=True,
        help="frequency of the mode at the first point [Hz]; with --kn a comma list (one track each)",
    )
    p.add_argument("--mu", default="0:0.5:101", help="START:STOP:COUNT (default 0:0.5:101); with --kn one value")
    p.add_argument(
        "--kn",
        default="",
        help="sweep k_n per length instead, START:STOP:COUNT [N/m^2] at the fixed --mu (Fig. 4.17-4.18)",
    )
    p.add_argument("--out", required=True)


def _args_rotor_stator(p) -> None:
    _file_out(p)
    p.add_argument("--n", type=int, default=6, help="nodal diameters of the waves to follow (default 6)")


def _args_build_fmus(p) -> None:
    p.add_argument(
        "--out", "--fmu-dir", default=None, help="FMU folder (default: the checkout's fmus/, else the user cache)"
    )
    p.add_argument("--force", action="store_true", help="rebuild even if up to date")
    p.add_argument(
        "--fmi",
        type=int,
        choices=(2, 3),
        default=2,
        help="FMI version: 2 (default) or 3 (pythonfmu3; default folder <FMU folder>/fmi3)",
    )


def _args_cosim(p) -> None:
    _file_out(p, "output folder (written atomically)")
    p.add_argument("--method", default="implicit", help="jacobi, gauss_seidel or implicit (default)")
    p.add_argument("--step", type=float, default=1e-5, help="communication step [s] (default 1e-5)")
    p.add_argument("--hold", default="foh", help="implicit method: foh (inputs linear over the step) or zoh")
    p.add_argument("--stop-time", type=float, help="override the scenario's stop time [s]")
    p.add_argument("--no-compare", action="store_true", help="skip the monolithic reference run")
    _fmu_folder(p)
    _quiet(p, "no progress bar")


def _args_export_ssp(p) -> None:
    _file_out(p, "package file, .ssp")
    p.add_argument(
        "--version",
        default="1.0",
        choices=["1.0", "2.0"],
        help="SSP version attribute, same content: 1.0 (default: Ecos, fmpy.ssp and libcosim all read "
        "it; Ecos and fmpy refuse 2.0) or 2.0 (libcosim only); docs/ssp_and_masters.md",
    )
    p.add_argument(
        "--interface",
        default="direct",
        choices=["direct", "predictive"],
        help="contact FMU: direct (FrictionInterface) or predictive (PredictiveFrictionInterface: the "
        "stiff loop inside, for a plain fixed-step master at 10 us; docs/ssp_and_masters.md)",
    )
    p.add_argument(
        "--step",
        type=float,
        help="fixed communication step written for libcosim [s] (default: 1e-6 "
        "direct, 1e-5 predictive; Ecos takes the step as an argument)",
    )
    _fmu_folder(p)


def _args_stop(p) -> None:
    _file_out(p, "output folder")
    _fmu_folder(p)
    _quiet(p, "no progress lines")


def _args_export_modelica(p) -> None:
    p.add_argument("file")
    p.add_argument("--out", required=True, help="directory; the package goes to DIR/<name>/")
    p.add_argument("--name", default=None, help="package name (default: from the scenario's name)")
    p.add_argument("--within", default="", help="enclosing package, e.g. BrakeSqueal.Examples (default: top level)")


def _args_sweep(p) -> None:
    p.add_argument("file")
    p.add_argument(
        "--out",
        required=True,
        help="output folder: the Parquet store points/ (resumable), summary.json and the figures",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        help="address of a running Dask scheduler (default: a new LocalCluster of processes)",
    )
    p.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: the number of cores)")
    p.add_argument("--serial", action="store_true", help="run the points in this process, without Dask")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _args_disc_brake(p) -> None:
    _file_out(p, "output folder")
    p.add_argument(
        "--convergence",
        action="store_true",
        help="instead: convergence of the unstable eigenvalues with the pad mesh (contact nodes) and "
        "the number of modes",
    )


def _args_fe_modes(p) -> None:
    p.add_argument("model", choices=["table3.1", "table3.2", "table3.3", "table3.4", "ch4"])
    p.add_argument("--out", required=True)


@dataclass(frozen=True)
class Command:
    """One subcommand: its name, help line, argument builder and handler, named
    ``"module:function"`` with the module relative to the package (imported by :meth:`run`)."""

    name: str
    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    handler: str

    def run(self, args: argparse.Namespace) -> int:
        """Import the handler's module and call the handler; returns the exit status."""
        module, function = self.handler.split(":")
        return getattr(importlib.import_module(f"brakesqueal.{module}"), function)(args)


COMMANDS = (
    Command("run", "run a scenario (monolithic reference model)", _args_run, "cli.commands:cmd_run"),
    Command("modes", "modal tables of the scenario's disc and pin", _args_modes, "cli.analysis:cmd_modes"),
    Command(
        "export-modes", "write the disc and pin modal models as UFF (2411 + 55)", _file_out, "cli.analysis:cmd_export"
    ),
    Command(
        "linearize",
        "write the linear model (state space + M, Cd, K + the speed matrices D1, DR, DG, K1, KR, "
        "KGEO, KW) as .mat or .npz",
        _args_linearize,
        "cli.analysis:cmd_linearize",
    ),
    Command("cea", "complex eigenvalue analysis of the linear model", _args_cea, "cli.analysis:cmd_cea"),
    Command(
        "qep",
        "complex eigenvalue analysis of a model given by its system matrices (M, D1, DR, DG, K1, KR, "
        "KGEO) over speed: dense, sparse band or modal projection",
        _args_qep,
        "cli.analysis:cmd_qep",
    ),
    Command(
        "study",
        "parameter study of the linear model from the file's [study] table "
        "(stability map or tracked sweep, thesis Ch. 4)",
        _args_study,
        "cli.commands:cmd_study",
    ),
    Command(
        "energy",
        "work per cycle and phases of one mode over mu (thesis Sec. 4.4.2)",
        _args_energy,
        "cli.energy:cmd_energy",
    ),
    Command(
        "rotor-stator",
        "Ch. 2 rotor/stator report: frequencies vs subsystem stiffness, pure travelling waves, observer spectra",
        _args_rotor_stator,
        "cli.commands:cmd_rotor_stator",
    ),
    Command(
        "build-fmus",
        "build the FMI 2.0 (or, --fmi 3, the FMI 3.0) co-simulation FMUs (the five rig FMUs, "
        "the predictive friction interface, the brake and vehicle FMUs) from python_slaves/ "
        "(only when missing or stale)",
        _args_build_fmus,
        "cli.commands:cmd_build_fmus",
    ),
    Command(
        "cosim",
        "run a scenario through the five FMUs under the fmpy master "
        "(outputs as `run`, plus agreement with the monolithic reference)",
        _args_cosim,
        "cli.commands:cmd_cosim",
    ),
    Command(
        "export-ssp",
        "write the scenario's FMU system as an SSP package (.ssd, .ssv, FMUs)",
        _args_export_ssp,
        "cli.commands:cmd_export_ssp",
    ),
    Command(
        "export-modelica",
        "write a Modelica parameter record and example models (package DIR/<name>/) extending modelica/BrakeSqueal",
        _args_export_modelica,
        "studies.model.modelica_export:cmd_export_modelica",
    ),
    Command(
        "stop",
        "braking stop: the PinOnDiscBrake FMU in a quarter-vehicle FMU from the file's [vehicle] "
        "section under fmpy (time series, squeal against speed, real-time factor, SSP)",
        _args_stop,
        "cli.commands:cmd_stop",
    ),
    Command(
        "disc-brake-stop",
        "braking stop of a disc brake: the DiscBrake FMU (the file's brake = disc-brake "
        "scenario) in a quarter-vehicle FMU under fmpy, brake pressure from [vehicle] pressure_profile",
        _args_stop,
        "studies.stop.disc_brake:cmd_disc_brake_stop",
    ),
    Command(
        "frf",
        "FRFs of the linear model from the file's [frf] table, measured FRFs overlaid, modal "
        "parameter extraction (thesis Ch. 7)",
        _file_out,
        "studies.frf.run:cmd_frf",
    ),
    Command(
        "update",
        "model updating from the file's [updating] table: disc stiffness and a power-law "
        "contact across loads from Table 7.1 alone (beyond Sec. 7.3)",
        _file_out,
        "studies.frf.update:cmd_update",
    ),
    Command(
        "mistuning-search",
        "mistuning design search from the file's [mistuning_search] section: mass "
        "patterns ranked by frozen-angle CEA over the revolution and speeds, the best confirmed by the "
        "nonlinear model",
        _args_run,
        "studies.mistuning.search:cmd_mistuning_search",
    ),
    Command(
        "limit-cycle",
        "the limit cycle by harmonic balance from the CEA's unstable mode (harmonics by a "
        "convergence check, Floquet stability, the time integration overlaid); --continue: its branch in one "
        "parameter (Hopf point, folds, stability)",
        _args_limit_cycle,
        "cli.commands:cmd_limit_cycle",
    ),
    Command(
        "speed-study",
        "the scenario at each speed of its [speed_study] section (thesis Fig. 5.9): squeal "
        "level, contact loss and normal force against the speed",
        _args_speed_study,
        "studies.run.speed_study:cmd_speed_study",
    ),
    Command(
        "sweep",
        "parameter study of any scenario keys on Dask from a sweep file (grid, Monte Carlo or "
        "Saltelli; CEA or nonlinear per point): resumable Parquet store, squeal propensity, sensitivity, maps",
        _args_sweep,
        "studies.sweep.run:cmd_sweep",
    ),
    Command(
        "identify",
        "contact stiffness and damping from Table 7.1 (thesis Sec. 7.3)",
        _file_out,
        "cli.commands:cmd_identify",
    ),
    Command(
        "fe-modes",
        "3D FE modal model of a thesis disc / tophat / Ch. 4 disc and pin (Tables 3.1-3.4, UFF export, FE pin-on-disc)",
        _args_fe_modes,
        "cli.commands:cmd_fe_modes",
    ),
    Command(
        "disc-brake",
        "CEA of a disc-brake scenario (modal disc, two FE pads, area contact): unstable modes, "
        "participation, mode shapes, maps of mu x pressure, contact stiffness and lining modulus",
        _args_disc_brake,
        "cli.disc_brake:cmd_disc_brake",
    ),
)


def parser() -> argparse.ArgumentParser:
    """The argument parser of :data:`COMMANDS`."""
    top = argparse.ArgumentParser(prog="brakesqueal", description="Pin-on-disc brake-squeal models")
    sub = top.add_subparsers(dest="command", required=True)
    for cmd in COMMANDS:
        p = sub.add_parser(cmd.name, help=cmd.help)
        cmd.arguments(p)
        p.set_defaults(func=cmd.run)
    return top


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``brakesqueal COMMAND ...``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0, 2 on refused input, 130 when interrupted (or the handler's own).
    """
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except BrakeSquealError as exc:
        print(f"brakesqueal: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("brakesqueal: interrupted", file=sys.stderr)
        return 130
