"""The compiled kernels (``antiswing.compiled``): the ahead-of-time build equals numba's to the
bit, is used only where it is current, and keeps numba off the command line's cold path."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import antiswing.compiled as compiled
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples"


def _equal(a: Any, b: Any) -> bool:
    """Equal to the bit: arrays (NaN where NaN), tuples element-wise, scalars."""
    if isinstance(a, tuple):
        return isinstance(b, tuple) and len(a) == len(b) and all(map(_equal, a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()
    return bool(np.asarray(a).tobytes() == np.asarray(b).tobytes())


@pytest.fixture(scope="module")
def calls() -> dict[str, list[tuple[Any, ...]]]:
    """The arguments of the first calls of each ahead-of-time kernel in plans of the examples
    with several methods (none of them tuned for this test)."""
    seen: dict[str, list[tuple[Any, ...]]] = {}
    original = compiled.Kernel.__call__

    def record(self: compiled.Kernel, *args: Any) -> Any:
        if self.aot and len(seen.setdefault(self.export_name, [])) < 3:
            seen[self.export_name].append(args)
        return original(self, *args)

    cases = [
        ("paper.toml", "paper", ()),
        ("paper.toml", "exact", ("payload.cable_length=2.3", "move.duration=3.5")),
        ("paper.toml", "robust", ("planner.robust.tolerance=0", "move.duration=4.4")),
        ("paper.toml", "payload", ()),
        ("waypoints.toml", None, ()),
        ("stewart.toml", None, ()),
        ("offshore.toml", "zvd", ()),
    ]
    compiled.Kernel.__call__ = record  # type: ignore[method-assign]
    try:
        for name, method, overrides in cases:
            plan(load_scenario(EXAMPLES / name, overrides), method)
    finally:
        compiled.Kernel.__call__ = original  # type: ignore[method-assign]
    return seen


def test_the_build_is_current() -> None:
    """``make`` builds the kernels before the tests; a kernel changed since makes this fail
    (run ``make kernels``)."""
    used, reason = compiled.aot_status()
    assert used, f"the ahead-of-time kernels are not in use: {reason}"
    record = json.loads(compiled.AOT_RECORD.read_text())
    aot = {name for name, k in compiled.kernels().items() if k.aot}
    assert set(record["exports"]) == aot


def test_every_ahead_of_time_kernel_is_called_by_the_plans(
    calls: dict[str, list[tuple[Any, ...]]],
) -> None:
    aot = {name for name, k in compiled.kernels().items() if k.aot}
    assert aot
    assert aot <= set(calls), sorted(aot - set(calls))


def test_ahead_of_time_equals_numba_to_the_bit(calls: dict[str, list[tuple[Any, ...]]]) -> None:
    kernels = compiled.kernels()
    for name, arg_lists in calls.items():
        k = kernels[name]
        built = k.aot_function()
        assert built is not None, name
        for args in arg_lists:
            want = k.dispatcher()(*args)
            got = built(*(compiled._contiguous(a) for a in args))
            assert _equal(got, want), name


def test_ahead_of_time_on_perturbed_inputs(calls: dict[str, list[tuple[Any, ...]]]) -> None:
    """The same on inputs that no plan produced: every float of the recorded arguments scaled
    by random factors near 1 (NaNs and out-of-reach targets included where they arise)."""
    rng = np.random.default_rng(7)

    def perturb(x: Any) -> Any:
        if isinstance(x, np.ndarray):
            return x * rng.uniform(0.9, 1.1, x.shape)
        if isinstance(x, tuple):
            return tuple(perturb(y) for y in x)
        if isinstance(x, float):
            return x * float(rng.uniform(0.9, 1.1))
        return x

    kernels = compiled.kernels()
    for name, arg_lists in calls.items():
        k = kernels[name]
        built = k.aot_function()
        assert built is not None, name
        args = perturb(arg_lists[0])
        assert _equal(built(*(compiled._contiguous(a) for a in args)), k.dispatcher()(*args)), name


def test_a_strided_array_is_read_as_numba_reads_it() -> None:
    """The build reads C-contiguous float64 only; the call makes other arrays so first."""
    from antiswing.models.payload import _rk4

    sdd = np.linspace(-1.0, 1.0, 41)
    strided = np.repeat(sdd, 2)[::2]
    assert not strided.flags.c_contiguous
    args = (0.01, 1.0, 0.0, 9.81, 0.0, 0.0, 0.0, 0.0, np.array([0.0, 0.0, 0.1, 0.0]))
    assert _equal(_rk4(strided, *args), _rk4.dispatcher()(sdd, *args))


def test_a_build_from_other_sources_is_not_used(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    record = json.loads(compiled.AOT_RECORD.read_text())
    record["sources"] = "0" * 64
    stale = tmp_path / "_aot.json"
    stale.write_text(json.dumps(record))
    monkeypatch.setattr(compiled, "AOT_RECORD", stale)
    monkeypatch.setattr(compiled, "_aot", None)
    monkeypatch.setattr(compiled, "_aot_reason", None)
    assert compiled.aot_status() == (
        False,
        "built from other sources than these (make rebuilds it)",
    )
    monkeypatch.setattr(compiled, "_aot_reason", None)
    monkeypatch.setattr(compiled, "AOT_RECORD", tmp_path / "missing.json")
    assert not compiled.aot_status()[0]


def test_the_digest_follows_the_sources(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """A changed byte in a kernel module changes the digest (the build is then not used)."""
    before = compiled.source_digest()
    root = tmp_path / "antiswing"
    src = Path(compiled.__file__).parent
    for name in (*compiled.KERNEL_MODULES, "antiswing.compiled"):
        rel = Path(*name.split(".")[1:]).with_suffix(".py")
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_bytes((src / rel).read_bytes())
    monkeypatch.setattr(compiled, "__file__", str(root / "compiled.py"))
    assert compiled.source_digest() == before
    payload = root / "models" / "payload.py"
    payload.write_bytes(payload.read_bytes() + b"\n")
    assert compiled.source_digest() != before


def _cold(code: str, env: dict[str, str] | None = None) -> Iterator[str]:
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True, text=True, check=True, cwd=REPO, env={**os.environ, **(env or {})},
    )  # fmt: skip
    return iter(out.stdout.split())


COLD_PLAN = """
import sys
from antiswing import cli
try:
    cli.main(["plan", "examples/paper.toml", "--no-figures", "--out", sys.argv[-1]])
except SystemExit:
    pass
print("numba" in sys.modules, "scipy" in sys.modules)
"""


def test_a_cold_plan_imports_neither_numba_nor_scipy(tmp_path: Path) -> None:
    code = COLD_PLAN.replace("sys.argv[-1]", repr(str(tmp_path / "out")))
    numba_loaded, scipy_loaded = list(_cold(code))[-2:]
    assert (numba_loaded, scipy_loaded) == ("False", "False")
    # and with ANTISWING_JIT=1 the same plan runs numba's kernels, to the same file
    jit = tmp_path / "jit"
    numba_loaded, _ = list(
        _cold(COLD_PLAN.replace("sys.argv[-1]", repr(str(jit))), {"ANTISWING_JIT": "1"})
    )[-2:]
    assert numba_loaded == "True"
    assert (jit / "trajectory.csv").read_bytes() == (
        tmp_path / "out" / "trajectory.csv"
    ).read_bytes()
