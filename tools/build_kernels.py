"""Build the ahead-of-time kernels: ``src/antiswing/_aot*.so`` and its record ``_aot.json``.

``make`` runs it (``make demo`` and ``make test`` need it; it reruns when a kernel's module
changes). It plans the example scenarios with every kernel compiled by numba
(``ANTISWING_JIT=1``), takes the types each kernel marked ``aot=True`` was called with (arrays
made C-contiguous, as :mod:`antiswing.compiled` passes them), compiles those kernels with
``numba.pycc`` for this machine's CPU into one extension module, and writes the record of the
sources it was built from last, so that a half-finished build is never taken for a current one.
See :mod:`antiswing.compiled` for why (about 0.5 s of numba start-up per command).

Run:  python tools/build_kernels.py [--out-dir DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

os.environ["ANTISWING_JIT"] = "1"  # the warm-up runs numba's kernels (before antiswing loads)

import antiswing.compiled as compiled

REPO = Path(__file__).resolve().parents[1]
#: (scenario, method, ``--set`` overrides) whose plans call every ahead-of-time kernel.
WARM_UP = (
    ("paper.toml", "paper", ()),
    ("paper.toml", "exact", ()),
    ("paper.toml", "robust", ("planner.robust.tolerance=0", "move.duration=4")),
    ("paper.toml", "payload", ()),
    ("waypoints.toml", None, ()),
    ("stewart.toml", None, ()),
)


def _warm_up() -> None:
    """Plan the :data:`WARM_UP` cases (numba compiles each kernel for the types it meets)."""
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario

    for name, method, overrides in WARM_UP:
        sc = load_scenario(REPO / "examples" / name, overrides=overrides)
        plan(sc, method)


def _aot_signature(k: compiled.Kernel) -> object:
    """The one signature ``k`` is built for: its numba signatures with every array C-contiguous
    and writable, compiled by numba for those types (the return type is numba's)."""
    from numba.core import types

    def norm(t: types.Type) -> types.Type:
        if isinstance(t, types.Array):
            if t.dtype != types.float64:
                raise SystemExit(f"{k!r}: an ahead-of-time kernel takes float64 arrays, not {t}")
            return types.Array(t.dtype, t.ndim, "C")
        if isinstance(t, types.BaseTuple):
            return types.Tuple(tuple(norm(x) for x in t))
        return t

    disp = k.dispatcher()
    found = {tuple(norm(a) for a in sig.args) for sig in disp.nopython_signatures}
    if len(found) != 1:
        raise SystemExit(f"{k!r}: the warm-up called it with {len(found)} kinds of arguments")
    args = found.pop()
    disp.compile(args)
    for sig in disp.nopython_signatures:
        if tuple(sig.args) == args:
            return sig
    raise SystemExit(f"{k!r}: numba did not compile it for {args}")


def build(out_dir: Path) -> list[str]:
    """Build the extension module and its record into ``out_dir``; return the exports."""
    for name in compiled.KERNEL_MODULES:
        __import__(name)
    _warm_up()
    chosen = [k for k in compiled.kernels().values() if k.aot]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numba.pycc is pending deprecation (no replacement yet)
        from numba.pycc import CC

    name = compiled.AOT_MODULE.rsplit(".", 1)[-1]
    with tempfile.TemporaryDirectory() as tmp:
        cc = CC(name)
        cc.output_dir = tmp
        cc.target_cpu = "host"  # as numba's just-in-time compilation does
        cc.verbose = False
        for k in chosen:
            cc.export(k.export_name, _aot_signature(k))(k.py_func)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cc.compile()
        (built,) = Path(tmp).glob(f"{name}*.so")
        os.replace(built, out_dir / built.name)  # replaced whole; the record comes last
    import numba

    record = {
        "sources": compiled.source_digest(),
        "numba": numba.__version__,
        "python": sys.version.split()[0],
        "exports": sorted(k.export_name for k in chosen),
    }
    tmp_record = out_dir / (compiled.AOT_RECORD.name + ".part")
    tmp_record.write_text(json.dumps(record, indent=1) + "\n")
    os.replace(tmp_record, out_dir / compiled.AOT_RECORD.name)
    return record["exports"]  # type: ignore[return-value]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out-dir", type=Path, default=compiled.AOT_RECORD.parent)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    exports = build(args.out_dir)
    print(
        f"built {len(exports)} kernels ahead of time into {args.out_dir}/ in "
        f"{time.perf_counter() - t0:.0f} s: {', '.join(exports)}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
