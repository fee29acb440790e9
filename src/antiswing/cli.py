"""The ``antiswing`` command. ``main()`` only parses arguments and calls library functions.

Every error caused by the input (a bad file, an unknown key, an unreachable target, a broken
limit, a diverging learning) prints one line on stderr and exits with code 2; nothing is written.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

import numpy as np

from antiswing.errors import AntiswingError

if TYPE_CHECKING:
    from antiswing.checks.robustness import RobustnessResult
    from antiswing.planning.planner import Plan
    from antiswing.planning.scenario import Scenario

__all__ = ["main"]

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


def _one_line(text: str) -> str:
    """``text`` on one printable line: whitespace runs folded, control characters escaped."""
    folded = " ".join(text.split())
    return "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in folded)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {_one_line(message)} (see --help)\n")


def _floats(values: Sequence[str], n: int, what: str) -> list[float]:
    if len(values) != n:
        raise AntiswingError(f"{what} takes {n} numbers, got {len(values)}")
    try:
        out = [float(v) for v in values]
    except ValueError:
        raise AntiswingError(f"{what} takes {n} numbers, got {' '.join(values)!r}") from None
    if not all(np.isfinite(out)) or max(abs(x) for x in out) > 1e6:
        raise AntiswingError(
            f"{what} takes {n} finite numbers of magnitude at most 1e6, got {' '.join(values)!r}"
        )
    return out


def _print_json(doc: dict[str, Any]) -> None:
    print(json.dumps(doc, allow_nan=False))


def _cmd_fk(args: argparse.Namespace) -> int:
    from antiswing.models.cranes import get_crane
    from antiswing.models.kinematics import tcp_position

    crane = get_crane(args.crane)
    q = np.radians(_floats(args.q_deg, crane.n_joints, "--q-deg"))
    _print_json({"r": tcp_position(crane, q).tolist()})
    return 0


def _cmd_ik(args: argparse.Namespace) -> int:
    from antiswing.models.cranes import get_crane
    from antiswing.models.kinematics import ik

    crane = get_crane(args.crane)
    r = _floats(args.r, 3, "--r")
    near = None if args.near_deg is None else np.radians(_floats(args.near_deg, 3, "--near-deg"))
    _print_json({"q_deg": np.degrees(ik(crane, r, near)).tolist()})
    return 0


def _out_dir(args: argparse.Namespace, name: str) -> Path:
    return Path(args.out) if args.out else Path("out") / name


def _cmd_plan(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import render_outputs, write_outputs
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    p = plan(sc, args.method)
    baseline = None
    if not args.no_figures and p.method != "quintic":
        try:  # the plain quintic, drawn beside the plan in Fig. 7
            baseline = plan(sc, "quintic")
        except AntiswingError:
            baseline = None  # e.g. the quintic breaks a joint limit that the plan meets
    files = render_outputs(p, formats=args.format, baseline=baseline, figures=not args.no_figures)
    out = _out_dir(args, sc.name)
    write_outputs(files, out)
    if not args.quiet:
        m = p.metrics
        print(
            f"{sc.name}: method {m.method}, s(T_f) error {m.final_position_error_m:.3g} m, "
            f"residual swing {m.residual_swing_deg:.3g} deg, motion ends at "
            f"{m.motion_end_s:.3f} s; {p.message}"
        )
        if m.tcp_world_max_error_m is not None:  # a moving vessel (docs/vessel.md)
            print(
                f"vessel motion {sc.vessel.motion.kind}, compensation "
                f"{sc.control.compensation}: the world TCP leaves the planned line by up to "
                f"{m.tcp_world_max_error_m:.3g} m"
            )
        print(f"wrote {len(files)} files to {out}/")
    return 0


def _robustness_study(sc: Scenario, quiet: bool) -> RobustnessResult:
    """The robustness study with a progress bar on a terminal (none with ``--quiet``)."""
    from antiswing.checks.robustness import robustness
    from antiswing.progress import Progress

    with Progress("robustness", enabled=not quiet) as bar:
        return robustness(sc, progress=bar.update)


def _cmd_robustness(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import atomic_write, figure_png
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    res = _robustness_study(sc, args.quiet)
    png = figure_png(res.plot())
    out = _out_dir(args, sc.name)
    atomic_write(out / "robustness.json", (json.dumps(res.to_dict(), indent=2) + "\n").encode())
    atomic_write(out / "robustness.csv", _robustness_csv(res).encode())
    atomic_write(out / "robustness.png", png)
    if not args.quiet:
        print(res.table())
        print(f"wrote robustness.json, robustness.csv, robustness.png to {out}/")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    if args.video:
        os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported
    from antiswing.checks.validation import validate
    from antiswing.outputs.export import atomic_write, figure_png
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    if args.timestep is not None and not (0 < args.timestep <= 0.01):
        raise AntiswingError(f"--timestep must be in (0, 0.01] s, got {args.timestep}")
    p = plan(sc, args.method)
    if sc.vessel.moves:  # on a moving base: MuJoCo with the closed-loop controller in it
        return _validate_moving_base(args, sc, p)
    res = validate(p, timestep=args.timestep)
    doc = res.to_dict()
    png = figure_png(res.plot())
    mjcf = None
    if args.mjcf:
        from antiswing.simulation.multibody import build_mjcf

        mjcf = build_mjcf(
            sc.crane,
            cable_length=sc.cable_length,
            payload_mass=sc.payload_mass,
            damping_ratio=sc.damping,
            timestep=args.timestep,
            gravity=sc.gravity,
        )
    out = _out_dir(args, sc.name)
    for flag, path in (("--mjcf", args.mjcf), ("--video", args.video)):
        if path and Path(path).is_dir():
            raise AntiswingError(f"{flag} takes a file name, {path!r} is a directory")
    if args.video:  # rendered first (to a temporary name, then renamed): nothing else is
        from antiswing.simulation.multibody import render_video  # written if it fails

        # without antiswing (the plain quintic) first, then the planned move
        shown = [res.sim]
        with contextlib.suppress(AntiswingError):  # if the quintic breaks a limit: the plan alone
            shown.insert(0, validate(plan(sc, "quintic"), timestep=args.timestep).sim)
        render_video(sc.crane, shown, Path(args.video), fps=20.0, tail=3.0)
    if mjcf is not None:
        atomic_write(Path(args.mjcf), mjcf.encode())
    atomic_write(out / "validation.json", (json.dumps(doc, indent=2) + "\n").encode())
    atomic_write(out / "fig10_validation.png", png)
    if not args.quiet:
        print(
            f"{sc.name}, method {p.method}: TCP error {doc['tcp_max_error_m'] * 1e3:.4f} mm, "
            f"in-plane swing vs model {doc['swing_max_error_deg']:.4f} deg, out of plane "
            f"{doc['out_of_plane_max_deg']:.4f} deg, residual swing {doc['residual_swing_deg']:.4g}"
            f" deg (model {doc['model_residual_swing_deg']:.4g} deg)"
        )
        print(f"wrote validation.json, fig10_validation.png to {out}/")
    return 0


def _validate_moving_base(args: argparse.Namespace, sc: Scenario, p: Plan) -> int:
    from antiswing.outputs.export import atomic_write, figure_png
    from antiswing.simulation.moving_base import validate_moving_base

    for flag in ("mjcf", "video"):
        if getattr(args, flag):
            raise AntiswingError(f"--{flag} is not available on a moving base yet")
    res = validate_moving_base(p, timestep=args.timestep or 1e-3)
    doc = {**res.metrics, "model": res.model.metrics}
    png = figure_png(res.plot())
    out = _out_dir(args, sc.name)
    atomic_write(out / "validation.json", (json.dumps(doc, indent=2) + "\n").encode())
    atomic_write(out / "fig10_validation.png", png)
    if not args.quiet:
        m = res.metrics
        print(
            f"{sc.name} on a moving base, method {p.method}: MuJoCo payload error "
            f"{m['payload_max_error_m'] * 1e3:.3g} mm, hold swing {m['hold_swing_max_deg']:.3g} "
            f"deg; against the 3-D model: payload {m['payload_vs_model_max_m'] * 1e3:.3g} mm, "
            f"swing {m['swing_vs_model_max_deg']:.3g} deg"
        )
        print(f"wrote validation.json, fig10_validation.png to {out}/")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import write_outputs
    from antiswing.outputs.simulation import render_simulation
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario
    from antiswing.simulation.closedloop import simulate_scenario

    sc = load_scenario(args.scenario, args.set or [])
    res = simulate_scenario(sc, the_plan=plan(sc, args.method))
    files = render_simulation(res, sc.rate_hz, figures=not args.no_figures)
    out = _out_dir(args, sc.name)
    write_outputs(files, out)
    if not args.quiet:
        m = res.metrics
        print(
            f"{sc.name}: method {m['method']}, compensation {m['compensation']}, feedback "
            f"{m['feedback']}: payload error max {m['payload_max_error_m'] * 1e3:.3g} mm (rms "
            f"{m['payload_rms_error_m'] * 1e3:.3g} mm), world TCP error "
            f"{m['tcp_world_max_error_m'] * 1e3:.3g} mm, hold swing {m['hold_swing_max_deg']:.3g}"
            f" deg, {m['realtime_factor']:.0f}x real time; {res.message}"
        )
        print(f"wrote {', '.join(files)} to {out}/")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from antiswing.outputs.report import write_report
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    try:
        rob: RobustnessResult | None = _robustness_study(sc, args.quiet)
    except AntiswingError:
        rob = None  # no method plans: the report says why, method by method
    validation = None
    if not args.no_validation:
        from antiswing.checks.validation import validate

        try:
            validation = validate(plan(sc)).report_dict()
        except AntiswingError:
            validation = None  # the scenario's method cannot plan: the report says why
    path = write_report(sc, _out_dir(args, sc.name), validation=validation, robustness_result=rob)
    if not args.quiet:
        print(f"wrote {path} (self-contained; open it in a browser, no network needed)")
    return 0


def _cmd_motion(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import write_outputs
    from antiswing.outputs.vessel_motion import render_motion
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    files = render_motion(sc, args.duration)
    out = _out_dir(args, sc.name)
    write_outputs(files, out)
    if not args.quiet:
        print(
            f"{sc.name}: vessel motion {sc.vessel.motion.kind}; wrote {', '.join(files)} to {out}/"
        )
    return 0


def _robustness_csv(res: RobustnessResult) -> str:
    methods = list(res.residual_swing_deg)
    lines = ["error_pct," + ",".join(f"{m}_residual_swing_deg" for m in methods)]
    for i, e in enumerate(res.errors_pct):
        lines.append(f"{e:g}," + ",".join(f"{res.residual_swing_deg[m][i]:.9g}" for m in methods))
    return "\n".join(lines) + "\n"


def _add_scenario_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario TOML file, e.g. examples/paper.toml")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario key with a TOML value, e.g. payload.cable_length=4.5",
    )
    p.add_argument("--out", metavar="DIR", help="output folder (default out/<scenario name>)")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``antiswing`` command."""
    from antiswing.planning.planner import METHODS

    parser = _Parser(
        prog="antiswing",
        description="Swing-free TCP moves for knuckle-boom cranes: plan, export, validate.",
    )
    from antiswing import __version__

    parser.add_argument("--version", action="version", version=f"antiswing {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("fk", help="forward kinematics: TCP position (m) of joint angles (deg)")
    p.add_argument("--crane", default="paper", help="crane preset (paper, offshore)")
    p.add_argument("--q-deg", nargs="+", required=True, metavar="Q", help="joint angles, deg")
    p.set_defaults(func=_cmd_fk)

    p = sub.add_parser("ik", help="inverse kinematics: joint angles (deg) of a TCP position (m)")
    p.add_argument("--crane", default="paper", help="crane preset (paper, offshore)")
    p.add_argument("--r", nargs="+", required=True, metavar="X", help="TCP target x y z, m")
    p.add_argument("--near-deg", nargs="+", metavar="Q", help="pick the branch nearest this, deg")
    p.set_defaults(func=_cmd_ik)

    p = sub.add_parser("plan", help="plan a scenario and write metrics, trajectory, figures")
    _add_scenario_args(p)
    p.add_argument("--method", choices=METHODS, help="override planner.method")
    p.add_argument(
        "--format",
        nargs="+",
        choices=("csv", "json", "ros"),
        default=["csv"],
        help="trajectory formats: csv, json, ros (ROS 2 JointTrajectory YAML); default csv",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=_cmd_plan)

    p = sub.add_parser("robustness", help="residual swing against cable-length error, -20..+20 %")
    _add_scenario_args(p)
    p.set_defaults(func=_cmd_robustness)

    p = sub.add_parser("validate", help="run the plan in MuJoCo and compare it with the model")
    _add_scenario_args(p)
    p.add_argument("--method", choices=METHODS, help="override planner.method")
    p.add_argument("--timestep", type=float, default=1e-3, help="MuJoCo step, s (default 1e-3)")
    p.add_argument("--mjcf", metavar="FILE", help="also write the generated MuJoCo model (MJCF)")
    p.add_argument("--video", metavar="FILE.mp4", help="render the move offscreen to a video")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("simulate", help="run the plan in closed loop on the 3-D model, then a hold")
    _add_scenario_args(p)
    p.add_argument("--method", choices=METHODS, help="override planner.method")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figure")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("motion", help="write the vessel motion (motion.csv) and its plot")
    _add_scenario_args(p)
    p.add_argument(
        "--duration", type=float, metavar="S", help="seconds (default move.duration + hold_s)"
    )
    p.set_defaults(func=_cmd_motion)

    p = sub.add_parser("report", help="write one self-contained report.html of the scenario")
    _add_scenario_args(p)
    p.add_argument("--no-validation", action="store_true", help="skip the MuJoCo check")
    p.set_defaults(func=_cmd_report)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code (0 success, 2 bad input, 130 interrupted)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    from antiswing.progress import deferred_interrupts

    try:
        with deferred_interrupts():
            code: int = args.func(args)
    except (ValueError, OSError) as e:  # AntiswingError is a ValueError
        print(f"antiswing: error: {_one_line(str(e))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("antiswing: interrupted; no partial files were left", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SystemError as e:  # a second Ctrl-C inside compiled code
        if isinstance(e.__cause__, KeyboardInterrupt):
            print("antiswing: interrupted; no partial files were left", file=sys.stderr)
            return EXIT_INTERRUPTED
        raise
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
