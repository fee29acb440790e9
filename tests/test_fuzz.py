"""Fuzzing the scenario loader and the CLI: every input ends in success or a one-line error.

At least 10,000 generated scenarios and argument lists in all: wrong types, NaN and inf,
negative and zero lengths and durations, huge numbers, unknown keys, missing tables, non-UTF-8
bytes. A crash is a traceback (an exception other than the named errors), an exit code other
than 0 or 2, an error message of more than one line, or a NaN in an output file. The counts are
printed at the end of each test.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antiswing.cli import main
from antiswing.errors import AntiswingError
from antiswing.models.cranes import preset_table
from antiswing.planning.scenario import scenario_from_dict

LOADER_CASES = 6000
CLI_CASES = 4000

BASE: dict[str, Any] = {
    "name": "fuzz",
    "crane": "paper",
    "start": {"q_deg": [-50.0, 60.0, -60.0]},
    "move": {"direction": [-1.0, 2.0, 0.0], "distance": 3.0, "duration": 3.0},
    "payload": {"cable_length": 1.0},
    "planner": {"method": "exact"},
}
KEYS = [
    ("name",),
    ("crane",),
    ("start", "q_deg"),
    ("move", "direction"),
    ("move", "distance"),
    ("move", "duration"),
    ("payload", "cable_length"),
    ("payload", "damping"),
    ("payload", "mass"),
    ("payload", "gravity"),
    ("planner", "method"),
    ("planner", "profile"),
    ("planner", "antiswing", "alpha"),
    ("planner", "antiswing", "gamma"),
    ("planner", "learning", "eta"),
    ("planner", "learning", "iterations"),
    ("limits", "max_accel"),
    ("limits", "deck_height"),
    ("output", "rate_hz"),
    ("bogus",),
    ("move", "bogus"),
    # crane table keys: they mutate the table of BASE_TABLE (a string crane has no keys)
    ("crane", "name"),
    ("crane", "lengths"),
    ("crane", "q_min_deg"),
    ("crane", "q_max_deg"),
    ("crane", "qd_max_deg_s"),
    ("crane", "joint_names"),
    ("crane", "w"),
    ("crane", "tcp"),
]
#: BASE with the paper crane as a table (lengths form), for the crane.* mutations.
BASE_TABLE: dict[str, Any] = BASE | {"crane": preset_table("paper")}

special = st.sampled_from(
    [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e308, -1e308, 1e-300, 0, -5, 10**30]
)
numbers = st.one_of(
    special,
    st.floats(0.2, 20.0),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**6), 10**6),
)
scalars = st.one_of(
    numbers,
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(["paper", "offshore", "exact", "zv", "zvd", "quintic", "cycloidal"]),
)
values = st.one_of(
    scalars,
    st.lists(numbers, max_size=5),
    st.lists(scalars, max_size=4),
    st.dictionaries(st.text(max_size=6), scalars, max_size=3),
    st.none(),
    # nested arrays and tables, some deeper than the loader's limit of 8 levels
    st.recursive(
        numbers,
        lambda inner: st.one_of(
            st.lists(inner, min_size=1, max_size=2),
            st.dictionaries(st.sampled_from(["a", "w"]), inner, min_size=1, max_size=1),
        ),
        max_leaves=12,
    ),
)
mutation = st.tuples(st.sampled_from(KEYS), values, st.booleans())


def _mutate(base: dict[str, Any], muts: list[tuple[tuple[str, ...], Any, bool]]) -> Any:
    d = copy.deepcopy(base)
    for key, value, delete in muts:
        node: Any = d
        for k in key[:-1]:
            if not isinstance(node, dict):
                break
            node = node.setdefault(k, {})
        else:
            if isinstance(node, dict):
                if delete and key[-1] in node:
                    del node[key[-1]]
                elif value is not None:
                    node[key[-1]] = value
                else:
                    node[key[-1]] = {}  # a table where a value belongs, or a missing table
    return d


class Tally:
    def __init__(self) -> None:
        self.cases = 0
        self.ok = 0
        self.refused = 0
        self.crashes: list[str] = []


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f'"{k}" = {_toml_value(x)}' for k, x in v.items()) + "}"
    return '""'


def _toml(d: dict[str, Any]) -> str:
    return "".join(f'"{k}" = {_toml_value(v)}\n' for k, v in d.items())


def test_fuzz_scenario_loader(capsys: pytest.CaptureFixture[str]) -> None:
    tally = Tally()

    @settings(
        max_examples=LOADER_CASES,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(st.sampled_from([BASE, BASE_TABLE]), st.lists(mutation, max_size=5))
    def run(base: dict[str, Any], muts: list[tuple[tuple[str, ...], Any, bool]]) -> None:
        tally.cases += 1
        data = _mutate(base, muts)
        try:
            sc = scenario_from_dict(data)
        except AntiswingError as e:
            tally.refused += 1
            if "\n" in str(e) or not str(e):
                tally.crashes.append(f"multi-line or empty error for {data!r}: {e!r}")
            return
        except Exception as e:  # a traceback: the crash this test hunts
            tally.crashes.append(f"{type(e).__name__}: {e} for {data!r}")
            return
        tally.ok += 1
        for x in (sc.distance, sc.duration, sc.cable_length, sc.rate_hz, sc.damping):
            if not math.isfinite(x):
                tally.crashes.append(f"non-finite value accepted in {data!r}")

    run()
    with capsys.disabled():
        print(
            f"\nfuzz scenario loader: {tally.cases} cases, {tally.ok} accepted, "
            f"{tally.refused} refused with one-line errors, {len(tally.crashes)} crashes"
        )
    assert tally.cases >= LOADER_CASES
    assert tally.ok > 0
    assert not tally.crashes, tally.crashes[:3]


plausible = st.builds(
    lambda cable, duration, method, rate: _mutate(
        BASE,
        [
            (("payload", "cable_length"), cable, False),
            (("move", "duration"), duration, False),
            (("planner", "method"), method, False),
            (("output", "rate_hz"), rate, False),
        ],
    ),
    st.floats(0.3, 3.0),
    st.floats(3.0, 8.0),
    st.sampled_from(["quintic", "paper", "zv", "zvd", "exact"]),
    st.sampled_from([10.0, 50.0, 100.0, 33.3]),
)


def _reject(token: str) -> float:
    raise ValueError(f"non-finite JSON constant {token}")


def _non_finite_outputs(out_dir: Path) -> list[str]:
    """Names of output files that hold a NaN or an infinity."""
    bad = []
    metrics = out_dir / "metrics.json"
    if metrics.exists():
        try:
            json.loads(metrics.read_text(), parse_constant=_reject)
        except ValueError:
            bad.append(metrics.name)
    csv = out_dir / "trajectory.csv"
    if csv.exists():
        table = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
        if not np.all(np.isfinite(table)):
            bad.append(csv.name)
    return bad


def _run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as e:  # argparse: --help (0) or a usage error (2)
            code = int(e.code) if isinstance(e.code, int) else 2
    return code, out.getvalue(), err.getvalue()


argument = st.one_of(
    st.sampled_from(
        ["--crane", "paper", "offshore", "--q-deg", "--r", "--near-deg", "--set", "--out",
         "--method", "exact", "zv", "--format", "csv", "json", "ros", "--no-figures", "--quiet",
         "-50", "60", "-60", "1e309", "nan", "inf", "-", "--", "=", "move.distance=1e9",
         "payload.cable_length=-1", "planner.method=paper", "move.duration=0",
         "--strict", "--methods", "--errors-pct", "-20:20:9", "crane.lengths=[1,2,3,4,5]",
         "crane.qd_max_deg_s=[1,1,1]", 'crane.name="x<y"', "crane.joint_names=[1,2]"]
    ),
    st.text(max_size=8),
    st.floats(allow_nan=True).map(repr),
)  # fmt: skip
commands = st.sampled_from(["fk", "ik", "plan", "robustness", "validate", "bogus", ""])


def test_fuzz_cli(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    tally = Tally()
    tmp = tmp_path
    scen = tmp / "scen.toml"

    @settings(
        max_examples=CLI_CASES,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(
        commands,
        st.lists(argument, max_size=7),
        st.one_of(
            st.lists(mutation, max_size=2).map(lambda m: _toml(_mutate(BASE, m)).encode()),
            plausible.map(lambda d: _toml(d).encode()),
            st.binary(max_size=64),
            st.just(b"\xff\xfe not utf-8 \x80"),
        ),
        st.booleans(),
    )
    def run(cmd: str, args: list[str], file_bytes: bytes, planned: bool) -> None:
        tally.cases += 1
        out_dir = tmp / f"out{tally.cases}"
        if cmd in ("plan", "robustness", "validate"):
            scen.write_bytes(file_bytes)
            if cmd == "plan" and planned:
                extra = args[:1] if len(args) % 2 else []  # half the plans get no junk argument
                argv = [cmd, str(scen), "--no-figures", "--out", str(out_dir), *extra]
            else:  # robustness and validate are slow: run them only on inputs they refuse
                argv = [cmd, str(scen), "--out", str(out_dir), "--set", "move.distance=-1", *args]
        else:
            argv = [cmd, *args] if cmd else args
        try:
            code, _, err = _run_cli(argv)
        except Exception as e:  # a traceback escaped main()
            tally.crashes.append(f"{type(e).__name__}: {e} for {argv!r}")
            return
        if code == 0:
            tally.ok += 1
            bad = _non_finite_outputs(out_dir)
            if bad:
                tally.crashes.append(f"NaN/inf in {bad} for {argv!r}")
        elif code == 2:
            tally.refused += 1
            lines = err.strip().splitlines()
            if len(lines) != 1 or "Traceback" in err:
                tally.crashes.append(f"stderr not one line for {argv!r}: {err!r}")
            if out_dir.exists() and any(out_dir.iterdir()):
                tally.crashes.append(f"files written on error for {argv!r}")
        elif code == 3 and cmd == "plan" and "--strict" in argv:
            tally.ok += 1  # written, but the objective missed
        else:
            tally.crashes.append(f"exit code {code} for {argv!r}: {err!r}")

    run()
    with capsys.disabled():
        print(
            f"\nfuzz CLI: {tally.cases} cases, {tally.ok} succeeded, {tally.refused} refused "
            f"with exit code 2 and one line, {len(tally.crashes)} crashes"
        )
    assert tally.cases >= CLI_CASES
    assert tally.ok >= 20  # enough runs get through to check their output files
    assert not tally.crashes, tally.crashes[:3]
