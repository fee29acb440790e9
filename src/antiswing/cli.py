"""The ``antiswing`` command. ``main()`` only parses arguments and calls library functions.

Every error caused by the input (a bad file, an unknown key, an unreachable target, a broken
limit, a diverging learning) prints one line on stderr and exits with code 2; nothing is written.
``plan --strict`` exits with code 3 when the plan misses the control objective. An interrupt
(Ctrl-C, SIGTERM, SIGHUP) prints one line and exits with 128 + the signal number (130 for
Ctrl-C); the result directory is then as it was before the command.

Each command writes one result directory, as a whole (:func:`antiswing.outputs.export.result_dir`):
by default ``out/<name>/<method>/`` (plan), ``out/<name>/<method>/validation/`` (validate),
``out/<name>/robustness/`` and ``out/<name>/report/``; ``--out DIR`` names it instead.

This module imports nothing heavy at import time (not even numpy), so that an interrupt during
start-up is caught by :func:`main` like any other.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import gc
import json
import math
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from antiswing.errors import AntiswingError

if TYPE_CHECKING:
    from antiswing.checks.robustness import RobustnessResult
    from antiswing.planning.planner import Plan
    from antiswing.planning.scenario import Scenario

__all__ = ["EXIT_BAD_INPUT", "EXIT_INTERRUPTED", "EXIT_MISSED_OBJECTIVE", "build_parser", "main"]

EXIT_BAD_INPUT = 2
#: ``plan --strict``: the plan was written but misses the control objective.
EXIT_MISSED_OBJECTIVE = 3
#: Ctrl-C; SIGTERM and SIGHUP give 128 + their number (143, 129).
EXIT_INTERRUPTED = 130
#: Longest error message printed, characters (a value in it is already shortened).
MAX_MESSAGE = 1000


def _one_line(text: str) -> str:
    """``text`` on one printable line: whitespace runs folded, control characters escaped, at
    most :data:`MAX_MESSAGE` characters."""
    folded = " ".join(text.split())
    if len(folded) > MAX_MESSAGE:
        folded = folded[: MAX_MESSAGE - 3] + "..."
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
    if not all(math.isfinite(x) for x in out) or max(abs(x) for x in out) > 1e6:
        raise AntiswingError(
            f"{what} takes {n} finite numbers of magnitude at most 1e6, got {' '.join(values)!r}"
        )
    return out


def _print_json(doc: dict[str, Any]) -> None:
    print(json.dumps(doc, allow_nan=False))


def _cmd_fk(args: argparse.Namespace) -> int:
    import numpy as np

    from antiswing.models.kinematics import tcp_position
    from antiswing.planning.scenario import load_crane

    crane = load_crane(args.crane)
    q = np.radians(_floats(args.q_deg, crane.n_joints, "--q-deg"))
    _print_json({"r": tcp_position(crane, q).tolist()})
    return 0


def _cmd_ik(args: argparse.Namespace) -> int:
    import numpy as np

    from antiswing.models.inverse_kinematics import ik
    from antiswing.planning.scenario import load_crane

    crane = load_crane(args.crane)
    r = _floats(args.r, 3, "--r")
    near = None if args.near_deg is None else np.radians(_floats(args.near_deg, 3, "--near-deg"))
    _print_json({"q_deg": np.degrees(ik(crane, r, near)).tolist()})
    return 0


def _out_dir(args: argparse.Namespace, *default: str) -> Path:
    """``--out``, or ``out/<default...>``."""
    return Path(args.out) if args.out else Path("out").joinpath(*default)


def _wrote(out: Path, names: Sequence[str], elsewhere: Sequence[Path] = ()) -> str:
    """The final line: every file written."""
    text = f"wrote {out}/: {', '.join(names)}"
    if elsewhere:
        text += f"; and {', '.join(map(str, elsewhere))}"
    return text


def _cmd_plan(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import render_outputs, write_result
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
    out = _out_dir(args, sc.name, p.method)
    write_result(files, out)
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
        print(_wrote(out, list(files)))
    return EXIT_MISSED_OBJECTIVE if args.strict and not p.success else 0


def _robustness_study(
    sc: Scenario,
    quiet: bool,
    *,
    methods: Sequence[str] | None = None,
    errors_pct: Sequence[float] | None = None,
) -> RobustnessResult:
    """The robustness study with a progress bar on a terminal (none with ``--quiet``)."""
    from antiswing.checks.robustness import robustness
    from antiswing.progress import Progress

    kw: dict[str, Any] = {}
    if methods:
        kw["methods"] = list(dict.fromkeys(methods))
    if errors_pct is not None:
        kw["errors_pct"] = errors_pct
    with Progress("robustness", enabled=not quiet) as bar:
        return robustness(sc, progress=bar.update, **kw)


#: Most cable-length errors one robustness study takes.
MAX_ERRORS = 201


def _errors_pct(text: str) -> list[float]:
    """``--errors-pct``: ``LO:HI:N`` (N evenly spaced values) or a comma-separated list, %."""
    bad = AntiswingError(
        f"--errors-pct takes LO:HI:N (e.g. -20:20:9, N from 1 to {MAX_ERRORS}) or a list "
        f"such as -10,0,10, each > -100 %, got {text!r}"
    )
    parts = text.split(":")
    try:
        if len(parts) == 3:
            lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
            if not 1 <= n <= MAX_ERRORS or not lo <= hi:
                raise bad
            vals = [lo] if n == 1 else [lo + (hi - lo) * i / (n - 1) for i in range(n)]
        elif len(parts) == 1:
            vals = [float(x) for x in text.split(",")]
        else:
            raise bad
    except ValueError:
        raise bad from None
    if not vals or len(vals) > MAX_ERRORS:
        raise bad
    if not all(math.isfinite(v) and -100 < v <= 1000 for v in vals):
        raise bad
    return vals


def _cmd_robustness(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import figure_png, write_result
    from antiswing.planning.scenario import load_scenario

    errors = None if args.errors_pct is None else _errors_pct(args.errors_pct)
    sc = load_scenario(args.scenario, args.set or [])
    res = _robustness_study(sc, args.quiet, methods=args.methods, errors_pct=errors)
    files = {
        "robustness.json": (json.dumps(res.to_dict(), indent=2) + "\n").encode(),
        "robustness.csv": _robustness_csv(res).encode(),
        "robustness.png": figure_png(res.plot()),
    }
    out = _out_dir(args, sc.name, "robustness")
    write_result(files, out)
    if not args.quiet:
        print(res.table())
        print(_wrote(out, list(files)))
    return 0


def _placed(flag: str, value: str | None) -> tuple[str | None, Path | None]:
    """Where ``--mjcf``/``--video`` go: a bare file name inside the result directory (first),
    a path with a directory there (second)."""
    if not value:
        return None, None
    if value.endswith(("/", os.sep)) or Path(value).is_dir():
        raise AntiswingError(f"{flag} takes a file name, {value!r} is a directory")
    if os.path.dirname(value):
        _refuse_foreign(flag, Path(value))
        return None, Path(value)
    if value in (".", ".."):
        raise AntiswingError(f"{flag} takes a file name, got {value!r}")
    return value, None


#: What every MJCF antiswing writes holds near its start (build_mjcf's comment).
_MJCF_MARK = b"<!-- Generated by antiswing."


def _refuse_foreign(flag: str, path: Path) -> None:
    """Refuse to replace a file that antiswing did not write: an existing ``--mjcf`` file must
    be one of its MJCF models, an existing ``--video`` file an MP4 (checked before any work)."""
    if not path.exists():
        return
    try:
        with path.open("rb") as f:
            head = f.read(4096)
    except OSError as e:
        raise AntiswingError(
            f"{flag}: cannot read the existing {str(path)!r}: {e.strerror}"
        ) from None
    ours = _MJCF_MARK in head if flag == "--mjcf" else head[4:8] == b"ftyp"
    if not ours:
        raise AntiswingError(
            f"{flag}: {str(path)!r} exists and antiswing did not write it; remove it or name "
            "another file"
        )


def _cmd_validate(args: argparse.Namespace) -> int:
    if args.video:
        os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported
    from antiswing.checks.validation import validate
    from antiswing.outputs.export import atomic_write, figure_png, result_dir
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    if args.timestep is not None and not (0 < args.timestep <= 0.01):
        raise AntiswingError(f"--timestep must be in (0, 0.01] s, got {args.timestep}")
    mjcf_name, mjcf_path = _placed("--mjcf", args.mjcf)
    video_name, video_path = _placed("--video", args.video)
    p = plan(sc, args.method)
    if p.payload_move is not None:  # the crane's joints and its winch driven, on any base
        return _validate_payload(args, p)
    if sc.vessel.moves:  # on a moving base: MuJoCo with the closed-loop controller in it
        return _validate_moving_base(args, sc, p)
    res = validate(p, timestep=args.timestep)
    doc = res.to_dict()
    files = {
        "validation.json": (json.dumps(doc, indent=2) + "\n").encode(),
        "fig10_validation.png": figure_png(res.plot()),
    }
    if args.mjcf:
        from antiswing.simulation.mujoco import build_mjcf

        mjcf = build_mjcf(
            sc.crane,
            cable_length=sc.cable_length,
            payload_mass=sc.payload_mass,
            damping_ratio=sc.damping,
            timestep=args.timestep,
            gravity=sc.gravity,
        ).encode()
        if mjcf_name:
            files[mjcf_name] = mjcf
    out = _out_dir(args, sc.name, p.method, "validation")
    elsewhere = []
    with result_dir(out) as tmp:
        if args.video:  # rendered first: nothing is written if it fails
            from antiswing.simulation.mujoco import render_video

            # without antiswing (the plain quintic) first, then the planned move
            shown = [res.sim]
            with contextlib.suppress(AntiswingError):  # a quintic beyond a limit: the plan alone
                shown.insert(0, validate(plan(sc, "quintic"), timestep=args.timestep).sim)
            video = video_path or tmp / str(video_name)
            render_video(sc.crane, shown, video, fps=20.0, tail=3.0)
            if video_path is not None:
                elsewhere.append(video_path)
        for name, data in files.items():
            atomic_write(tmp / name, data)
    if mjcf_path is not None:
        atomic_write(mjcf_path, mjcf)
        elsewhere.append(mjcf_path)
    if not args.quiet:
        print(
            f"{sc.name}, method {p.method}: TCP error {doc['tcp_max_error_m'] * 1e3:.4f} mm, "
            f"in-plane swing vs model {doc['swing_max_error_deg']:.4f} deg, out of plane "
            f"{doc['out_of_plane_max_deg']:.4f} deg, residual swing {doc['residual_swing_deg']:.4g}"
            f" deg (model {doc['model_residual_swing_deg']:.4g} deg)"
        )
        names = [*files, *([video_name] if video_name else [])]
        print(_wrote(out, names, elsewhere))
    return EXIT_MISSED_OBJECTIVE if args.strict and not p.success else 0


def _validate_payload(args: argparse.Namespace, p: Any) -> int:
    """``validate`` of a ``payload`` plan: the crane in MuJoCo with its cable on a winch
    (validation.json, and with ``--mjcf`` that model)."""
    from antiswing.checks.payload_validation import validate_payload
    from antiswing.outputs.export import atomic_write
    from antiswing.simulation.winch import winch_mjcf

    if args.video:
        raise AntiswingError("--video is not available for the payload method yet")
    mjcf_name, mjcf_path = _placed("--mjcf", args.mjcf)  # a bare name: into the result dir
    step = 1e-3 if args.timestep is None else args.timestep
    res = validate_payload(p, timestep=step)
    doc = res.to_dict()
    sc = p.scenario
    out = _out_dir(args, sc.name)
    written = ["validation.json"]
    if args.mjcf:
        xml = winch_mjcf(sc.crane, cable_length=sc.cable_length, payload_mass=sc.payload_mass,
                         timestep=step, gravity=sc.gravity, vessel=sc.vessel)  # fmt: skip
        atomic_write(mjcf_path or out / str(mjcf_name), xml.encode())
        written += [mjcf_name] if mjcf_name else []
    atomic_write(out / "validation.json", (json.dumps(doc, indent=2) + "\n").encode())
    if not args.quiet:
        print(
            f"{sc.name}, method payload, the crane in MuJoCo with its cable on a winch: payload "
            "off its path by up to "
            f"{doc['payload_path_max_error_m'] * 1e3:.4f} mm, off the target after the move by "
            f"{doc['payload_rest_max_error_m'] * 1e3:.4f} mm, residual swing "
            f"{doc['residual_swing_deg']:.4g} deg"
        )
        print(_wrote(out, written, [mjcf_path] if mjcf_path else []))
    return EXIT_MISSED_OBJECTIVE if args.strict and not p.success else 0


def _validate_moving_base(args: argparse.Namespace, sc: Scenario, p: Plan) -> int:
    from antiswing.outputs.export import atomic_write, figure_png
    from antiswing.simulation.moving_base import validate_moving_base

    for flag in ("mjcf", "video"):
        if getattr(args, flag):
            raise AntiswingError(f"--{flag} is not available on a moving base yet")
    res = validate_moving_base(p, timestep=args.timestep or 1e-3)
    loop = res.model  # the controller's run: its joint commands, saturated or not
    doc = {
        "success": loop.success,
        "saturated": bool(loop.metrics["saturated"]),
        "message": loop.message,
        **res.metrics,
        "model": loop.metrics,
    }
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
            f"swing {m['swing_vs_model_max_deg']:.3g} deg; the closed loop "
            + ("stayed " + loop.message if loop.success else "FAILED, " + loop.message)
        )
        print(_wrote(out, ["validation.json", "fig10_validation.png"]))
    return EXIT_MISSED_OBJECTIVE if args.strict and not (p.success and loop.success) else 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import write_outputs
    from antiswing.outputs.simulation import render_simulation
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario
    from antiswing.simulation.closedloop import simulate_scenario

    sc = load_scenario(args.scenario, args.set or [])
    res = simulate_scenario(sc, the_plan=plan(sc, args.method))
    files = render_simulation(res, sc.rate_hz, figures=not args.no_figures)
    out = _out_dir(args, sc.name, args.method or sc.method, "simulation")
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
        print(_wrote(out, list(files)))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import result_dir
    from antiswing.outputs.report import write_report
    from antiswing.planning.planner import plan_feasible
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    try:
        rob: RobustnessResult | None = _robustness_study(sc, args.quiet)
    except AntiswingError:
        rob = None  # no method plans: the report says why, method by method
    validation: Any = None
    if not args.no_validation:  # the check `antiswing validate` runs of the method shown
        from antiswing.checks.validation import validate_plan

        try:
            shown = plan_feasible(sc, args.method).plan
            if sc.vessel.moves and shown.payload_move is None:  # the closed loop in MuJoCo
                from antiswing.simulation.moving_base import validate_moving_base

                validation = validate_moving_base(shown)
            else:  # a line plan on a still base, a payload plan (its winch) on any base
                validation = validate_plan(shown)
        except AntiswingError:
            validation = None  # the method cannot plan: the report says why
    out = _out_dir(args, sc.name, "report")
    with result_dir(out) as tmp:
        name = write_report(
            sc, tmp, method=args.method, validation=validation, robustness_result=rob
        ).name
    if not args.quiet:
        print(f"{_wrote(out, [name])} (self-contained; open it in a browser, no network needed)")
    return 0


def _cmd_motion(args: argparse.Namespace) -> int:
    from antiswing.outputs.export import write_outputs
    from antiswing.outputs.vessel_motion import render_motion
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    files = render_motion(sc, args.duration)
    out = _out_dir(args, sc.name, "motion")
    write_outputs(files, out)
    if not args.quiet:
        print(f"{sc.name}: vessel motion {sc.vessel.motion.kind}")
        print(_wrote(out, list(files)))
    return 0


#: Metrics drawn by `antiswing sweep` unless --metric says otherwise.
_SWEEP_METRICS = {
    "plan": ("residual_swing_deg", "max_swing_deg", "peak_tcp_accel_m_s2"),
    "simulate": ("payload_max_error_m", "hold_swing_max_deg"),
}


def _sweep_progress(bar: Any) -> Any:
    """A sweep progress callback drawing cases done, missed, refused and the rate on ``bar``."""
    import time

    t0 = time.perf_counter()

    def report(done: int, total: int, missed: int, refused: int) -> None:
        rate = done / max(time.perf_counter() - t0, 1e-9)
        bar.update(done, total, f"missed {missed}, refused {refused}, {rate:.3g} cases/s")

    return report


def _cmd_sweep(args: argparse.Namespace) -> int:
    from antiswing.campaigns.store import sweep_dir
    from antiswing.campaigns.sweep import parse_vary, sweep
    from antiswing.outputs.export import atomic_write, figure_png
    from antiswing.progress import Progress

    varies = [parse_vary(v) for v in args.vary]
    metrics = tuple(dict.fromkeys(args.metric or _SWEEP_METRICS[args.run]))
    out = Path(args.out) if args.out else Path("out") / Path(args.scenario).stem / "sweep"
    try:
        # the directory held (locked) until its last file is written
        with sweep_dir(out), Progress("sweep", enabled=not args.quiet) as bar:
            res = sweep(
                args.scenario,
                varies,
                overrides=args.set or [],
                run=args.run,
                workers=args.workers,
                scheduler=args.scheduler,
                out=out,
                require_metrics=metrics,
                progress=_sweep_progress(bar),
            )
            shown = [m for m in metrics if m in res.metric_names]
            names, why = ["results.csv", "sweep.json"], ""
            if shown and len(res.varies) <= 2:
                atomic_write(out / "sweep.png", figure_png(res.plot(shown)))
                names.append("sweep.png")
            else:
                why = (
                    f" (no plot: {len(res.varies)} keys vary)" if shown else " (no plot: no metric)"
                )
    except KeyboardInterrupt as e:
        raise _sweep_kept(e, out) from None
    if not args.quiet:
        if res.skipped:
            print(f"skipped {res.skipped} cases already done in {out}/")
        print(res.summary())
        print(_wrote(out, names) + why)
    return 0


def _sweep_kept(e: KeyboardInterrupt, out: Path) -> KeyboardInterrupt:
    """An interrupted sweep or operability run: ``e`` told what the directory keeps (a
    resumable sweep keeps its done cases; :func:`_interrupted` says so)."""
    left = "no case was done, nothing was written"
    if (out / "results.csv").exists():
        left = (
            f"the cases done are kept in {out}/ (results.csv, sweep.json): run it again to resume"
        )
    e.left = left  # type: ignore[attr-defined]
    return e


def _cmd_operability(args: argparse.Namespace) -> int:
    from antiswing.campaigns.operability import operability
    from antiswing.campaigns.store import sweep_dir
    from antiswing.outputs.export import atomic_write, figure_png
    from antiswing.progress import Progress

    out = Path(args.out) if args.out else Path("out") / Path(args.scenario).stem / "operability"
    try:
        # the directory held (locked) until its last file is written
        with sweep_dir(out), Progress("operability", enabled=not args.quiet) as bar:
            res = operability(
                args.scenario,
                args.hs,
                args.tp,
                args.criterion,
                headings=args.headings,
                seeds=args.seeds,
                overrides=args.set or [],
                workers=args.workers,
                scheduler=args.scheduler,
                out=out,
                progress=_sweep_progress(bar),
            )
            atomic_write(out / "operability.csv", res.to_csv().encode())
            atomic_write(out / "operability.png", figure_png(res.plot()))
    except KeyboardInterrupt as e:
        raise _sweep_kept(e, out) from None
    if not args.quiet:
        print(res.table())
        print(f"{res.message}; {res.sweep.summary()}")
        print(_wrote(out, ["operability.csv", "operability.png", "results.csv", "sweep.json"]))
    return 0


def _cmd_fmu(args: argparse.Namespace) -> int:
    from antiswing.outputs.fmu import build_fmu
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(args.scenario, args.set or [])
    out = Path(args.out) if args.out else Path("out") / sc.name / "planner.fmu"
    p = plan(sc, args.method)
    build_fmu(p, out)
    if not args.quiet:
        print(f"{sc.name}: method {p.method}, {p.joints.t.size} samples to {p.joints.t[-1]:.3f} s")
        print(f"wrote {out} (FMI 2.0 co-simulation; needs Python 3 with numpy at run time)")
    return 0


def _add_campaign_args(p: argparse.ArgumentParser, out: str) -> None:
    """The scenario, --set, --out and --quiet of sweep, operability and fmu (whose --out is
    written into, or resumed, rather than replaced as a whole)."""
    p.add_argument("scenario", help="scenario TOML file, e.g. examples/paper.toml")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scenario key")
    p.add_argument("--out", metavar=out.split()[0], help=out)
    p.add_argument("--quiet", action="store_true", help="print nothing on success")


def _add_engine_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--workers", type=int, metavar="N", help="local worker processes (default: the cores)"
    )
    p.add_argument(
        "--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, tcp://HOST:PORT"
    )


def _cmd_pareto(args: argparse.Namespace) -> int:
    from antiswing.checks.pareto import pareto
    from antiswing.outputs.export import figure_png, write_result
    from antiswing.planning.scenario import load_scenario
    from antiswing.progress import Progress

    sc = load_scenario(args.scenario, args.set or [])
    with Progress("pareto", enabled=not args.quiet) as bar:
        res = pareto(sc, tolerance=args.tolerance, methods=args.methods, progress=bar.update)
    png = figure_png(res.plot())
    out = _out_dir(args, sc.name, "pareto")
    files = {"pareto.csv": res.to_csv().encode(), "pareto.png": png}
    write_result(files, out)
    if not args.quiet:
        print(res.to_markdown())
        print(_wrote(out, list(files)))
    return 0


def _robustness_csv(res: RobustnessResult) -> str:
    methods = list(res.residual_swing_deg)
    lines = ["error_pct," + ",".join(f"{m}_residual_swing_deg" for m in methods)]
    for i, e in enumerate(res.errors_pct):
        lines.append(f"{e:g}," + ",".join(f"{res.residual_swing_deg[m][i]:.9g}" for m in methods))
    return "\n".join(lines) + "\n"


def _unset(key: str) -> str:
    """``--unset KEY`` as the override that removes the key (applied in order with --set)."""
    from antiswing.planning.scenario import UNSET

    return UNSET + key


def _add_scenario_args(p: argparse.ArgumentParser, default_out: str) -> None:
    p.add_argument("scenario", help="scenario TOML file, e.g. examples/paper.toml")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario key with a TOML value, e.g. payload.cable_length=4.5 or "
        "crane.qd_max_deg_s=[10,10,10]",
    )
    p.add_argument(
        "--unset",
        action="append",
        dest="set",
        type=_unset,
        metavar="KEY",
        help="remove a key (or a table) of the file, so that its default applies, e.g. "
        "move.slew_deg when --set switches an arc to waypoints; applied in order with --set",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help=f"result directory, replaced as a whole (default {default_out})",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing on success")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``antiswing`` command."""
    from antiswing import __version__
    from antiswing.planning.problem import METHODS

    parser = _Parser(
        prog="antiswing",
        description="Swing-free TCP moves for knuckle-boom cranes: plan, export, validate.",
        epilog="Exit codes: 0 success, 2 bad input (one line on stderr, nothing written), "
        "3 plan --strict missed the control objective, 130 interrupted (143 SIGTERM, 129 SIGHUP).",
    )
    parser.add_argument("--version", action="version", version=f"antiswing {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    crane_help = "crane preset (paper, offshore) or a TOML file: a crane table or a scenario"

    p = sub.add_parser("fk", help="forward kinematics: TCP position (m) of joint angles (deg)")
    p.add_argument("--crane", default="paper", help=crane_help)
    p.add_argument("--q-deg", nargs="+", required=True, metavar="Q", help="joint angles, deg")
    p.set_defaults(func=_cmd_fk)

    p = sub.add_parser(
        "ik",
        help="inverse kinematics: joint angles (deg) of a TCP position (m), within the joint "
        "ranges",
    )
    p.add_argument("--crane", default="paper", help=crane_help)
    p.add_argument("--r", nargs="+", required=True, metavar="X", help="TCP target x y z, m")
    p.add_argument(
        "--near-deg",
        nargs="+",
        metavar="Q",
        help="pick the branch nearest this, deg (default 0 0 0)",
    )
    p.set_defaults(func=_cmd_ik)

    p = sub.add_parser("plan", help="plan a scenario and write metrics, trajectory, figures")
    _add_scenario_args(p, "out/<name>/<method>")
    p.add_argument("--method", choices=METHODS, help="override planner.method")
    p.add_argument(
        "--format",
        nargs="+",
        choices=("csv", "json", "ros", "mcap"),
        default=["csv"],
        help="trajectory formats: csv, json, ros (ROS 2 JointTrajectory YAML), mcap (ROS 2 "
        "JointTrajectory, JointState and TF messages in an MCAP log, as rosbag2 and Foxglove "
        "read it); default csv",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument(
        "--strict",
        action="store_true",
        help="exit with code 3 if the plan misses the control objective (the files are "
        "written all the same); for batch use",
    )
    p.set_defaults(func=_cmd_plan)

    p = sub.add_parser(
        "robustness",
        help="residual swing against cable-length error (default -20..+20 %%, 9 values)",
    )
    _add_scenario_args(p, "out/<name>/robustness")
    p.add_argument(
        "--methods",
        nargs="+",
        choices=METHODS,
        metavar="METHOD",
        help=f"methods to compare (default all: {', '.join(METHODS)})",
    )
    p.add_argument(
        "--errors-pct",
        metavar="LO:HI:N",
        help="cable-length errors, %% of the planned length: N evenly spaced from LO to HI "
        "(default -20:20:9), or a list such as -10,0,10",
    )
    p.set_defaults(func=_cmd_robustness)

    from antiswing.checks.pareto import DEFAULT_METHODS

    p = sub.add_parser(
        "pareto", help="move time against worst residual swing over a cable band: shapers, robust"
    )
    _add_scenario_args(p, "out/<name>/pareto")
    p.add_argument(
        "--tolerance",
        type=float,
        default=0.1,
        help="relative band of cable length, in [0, 0.5] (default 0.1: +-10 %%)",
    )
    p.add_argument(
        "--methods",
        nargs="+",
        choices=DEFAULT_METHODS,
        default=list(DEFAULT_METHODS),
        help="methods compared with the robust family (default all of them)",
    )
    p.set_defaults(func=_cmd_pareto)

    p = sub.add_parser("validate", help="run the plan in MuJoCo and compare it with the model")
    _add_scenario_args(p, "out/<name>/<method>/validation")
    p.add_argument("--method", choices=METHODS, help="override planner.method")
    p.add_argument("--timestep", type=float, default=1e-3, help="MuJoCo step, s (default 1e-3)")
    p.add_argument(
        "--mjcf",
        metavar="FILE",
        help="also write the generated MuJoCo model (MJCF); a bare name goes into the result "
        "directory; an existing file is replaced only if antiswing wrote it (an MJCF of its own)",
    )
    p.add_argument(
        "--video",
        metavar="FILE.mp4",
        help="render the move offscreen to a video; a bare name goes into the result directory; "
        "an existing file is replaced only if it is an MP4",
    )
    p.add_argument(
        "--strict",
        action="store_true",
        help="exit with code 3 if the plan misses the control objective or, on a moving base, "
        "the closed loop saturates a joint (the files are written all the same)",
    )
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("simulate", help="run the plan in closed loop on the 3-D model, then a hold")
    _add_scenario_args(p, "out/<name>/<method>/simulation")
    p.add_argument("--method", choices=METHODS, help="override planner.method")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figure")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser(
        "motion",
        help="write the vessel motion: motion.csv (a vessel.file log), motion_base.csv, a plot",
    )
    _add_scenario_args(p, "out/<name>/motion")
    p.add_argument(
        "--duration", type=float, metavar="S", help="seconds (default move.duration + hold_s)"
    )
    p.set_defaults(func=_cmd_motion)

    p = sub.add_parser("report", help="write one self-contained report.html of the scenario")
    _add_scenario_args(p, "out/<name>/report")
    p.add_argument(
        "--method", choices=METHODS, help="the method whose joints and MuJoCo check are shown"
    )
    p.add_argument("--no-validation", action="store_true", help="skip the MuJoCo check")
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser("sweep", help="plan (or simulate) every combination of varied keys, on Dask")
    _add_campaign_args(p, "DIR for results.csv, sweep.json, sweep.png (default out/<file>/sweep)")
    p.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="KEY=VALUES",
        help="a scenario key and its values: a TOML list a,b,c or a range start:stop:n",
    )
    p.add_argument("--run", choices=("plan", "simulate"), default="plan", help="default plan")
    p.add_argument("--metric", action="append", metavar="NAME", help="metric(s) to plot")
    _add_engine_args(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser(
        "operability", help="go / no-go per sea state (Hs x Tp), worst over wave seeds"
    )
    _add_campaign_args(p, "DIR for operability.csv/.png and the sweep (out/<file>/operability)")
    p.add_argument("--hs", required=True, metavar="VALUES", help="Hs, m: start:stop:n or a,b,c")
    p.add_argument("--tp", required=True, metavar="VALUES", help="Tp, s: start:stop:n or a,b,c")
    p.add_argument("--headings", metavar="VALUES", help="wave headings, deg (default: scenario)")
    p.add_argument("--seeds", type=int, default=1, metavar="N", help="wave seeds per sea state")
    p.add_argument(
        "--criterion",
        action="append",
        required=True,
        metavar="METRIC<=LIMIT",
        help="an operational limit, e.g. payload_max_error_m<=0.1 (repeat for more)",
    )
    _add_engine_args(p)
    p.set_defaults(func=_cmd_operability)

    p = sub.add_parser("fmu", help="write the plan as an FMI 2.0 co-simulation FMU")
    _add_campaign_args(
        p,
        "FILE.fmu to write (default out/<scenario name>/planner.fmu); an existing file is "
        "replaced only if it is an FMU antiswing wrote",
    )
    p.add_argument("--method", choices=METHODS, help="override planner.method")
    p.set_defaults(func=_cmd_fmu)
    return parser


def _interrupted(e: BaseException) -> int:
    signum = int(getattr(e, "signum", signal.SIGINT))
    name = signal.Signals(signum).name
    how = "interrupted" if signum == signal.SIGINT else f"interrupted by {name}"
    left = getattr(e, "left", "no partial files were left")  # a sweep's: what it kept
    print(f"antiswing: {how}; {left}", file=sys.stderr)
    return EXIT_INTERRUPTED if signum == signal.SIGINT else 128 + signum


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--errors-pct -20:20:9`` as ``--errors-pct=-20:20:9`` (argparse would take the value,
    which starts with ``-`` but is not a number, for an option)."""
    out: list[str] = []
    it = iter(argv)
    for a in it:
        if a == "--errors-pct":
            nxt = next(it, None)
            out.append(a if nxt is None else f"{a}={nxt}")
        else:
            out.append(a)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code.

    0 success, 2 bad input, 3 ``plan --strict`` missed the objective, 130 interrupted by
    Ctrl-C (128 + the signal number for SIGTERM and SIGHUP).
    """
    # as the process ends, Python's last garbage collections pass over every object of numpy,
    # scipy, numba and matplotlib to free nothing that matters (0.22 s of a cold ``plan`` with
    # its figures, 0.14 s without): move them out of the collector's sight first (an atexit
    # call runs before those passes; in-process callers only exit faster)
    atexit.unregister(gc.freeze)
    atexit.register(gc.freeze)
    try:
        from antiswing.progress import check_interrupt, deferred_interrupts

        # one deferred block from start-up on: a signal during an import (numpy's C extensions
        # would turn it into an ImportError) or between start-up and the command waits for the
        # next safe point
        with deferred_interrupts():
            parser = build_parser()
            args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
            check_interrupt()
            code: int = args.func(args)
    except (ValueError, OSError) as e:  # AntiswingError is a ValueError
        print(f"antiswing: error: {_one_line(str(e))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as e:
        return _interrupted(e)
    except SystemError as e:  # a second Ctrl-C inside compiled code
        if isinstance(e.__cause__, KeyboardInterrupt):
            return _interrupted(e.__cause__)
        raise
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
