"""Compare the tables (and stored designs) of two results folders: did a change move any number?

A refactoring must leave every table of ``gantry run`` unchanged. Run the same
experiments before and after the change into two results roots, then::

    python benchmarks/compare_tables.py REFERENCE_ROOT NEW_ROOT [--rtol 1e-9] [--designs]
    python benchmarks/compare_tables.py REFERENCE/tables.json NEW/tables.json [--rtol 1e-9]

Every ``<experiment>/tables.json`` under REFERENCE_ROOT is compared with the one
under NEW_ROOT (or the two files given): table by table, row by row, cell by cell. Numbers agree when
``|a - b| <= rtol * max(|a|, |b|)`` (``--atol`` adds an absolute floor, default 0);
strings, booleans and nulls must be equal. With ``--designs`` the stored
controller matrices (``designs/<id>/controller.npz``) are compared the same way,
array by array. Every difference is named (experiment, table, row, column, both
values, relative difference); the exit code is 1 if there is any, 0 otherwise.
Provenance, timings and the resolved experiment are not compared.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any, Iterator

import numpy as np


def _close(a: float, b: float, rtol: float, atol: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= max(atol, rtol * max(abs(a), abs(b)))


def _rel(a: float, b: float) -> float:
    scale = max(abs(a), abs(b))
    return 0.0 if scale == 0 else abs(a - b) / scale


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def compare_values(ref: Any, new: Any, where: str, *, rtol: float, atol: float = 0.0) -> Iterator[str]:
    """Differences between two JSON values (recursively), each named by its path ``where``."""
    if _is_number(ref) and _is_number(new):
        if not _close(float(ref), float(new), rtol, atol):
            yield f"{where}: {ref!r} -> {new!r} (relative {_rel(float(ref), float(new)):.3g})"
        return
    if isinstance(ref, dict) and isinstance(new, dict):
        for k in sorted(set(ref) | set(new), key=str):
            if k not in new:
                yield f"{where}.{k}: only in the reference ({ref[k]!r})"
            elif k not in ref:
                yield f"{where}.{k}: only in the new results ({new[k]!r})"
            else:
                yield from compare_values(ref[k], new[k], f"{where}.{k}", rtol=rtol, atol=atol)
        return
    if isinstance(ref, list) and isinstance(new, list):
        if len(ref) != len(new):
            yield f"{where}: {len(ref)} entries -> {len(new)} entries"
        for i, (a, b) in enumerate(zip(ref, new)):
            label = a.get("controller", a.get("id", i)) if isinstance(a, dict) else i
            yield from compare_values(a, b, f"{where}[{label}]" if label == i else f"{where}[{i}: {label}]",
                                      rtol=rtol, atol=atol)
        return
    if ref != new:
        yield f"{where}: {ref!r} -> {new!r}"


def compare_arrays(ref: dict[str, np.ndarray], new: dict[str, np.ndarray], where: str, *,
                   rtol: float, atol: float = 0.0) -> Iterator[str]:
    """Differences between two sets of named arrays (e.g. a ``controller.npz``)."""
    for k in sorted(set(ref) | set(new)):
        if k not in new or k not in ref:
            yield f"{where}.{k}: only in the {'reference' if k in ref else 'new results'}"
            continue
        a, b = np.asarray(ref[k], dtype=float), np.asarray(new[k], dtype=float)
        if a.shape != b.shape:
            yield f"{where}.{k}: shape {a.shape} -> {b.shape}"
            continue
        scale = np.maximum(np.abs(a), np.abs(b))
        bad = np.abs(a - b) > np.maximum(atol, rtol * scale)
        if np.any(bad):
            i = np.unravel_index(int(np.argmax(np.where(bad, np.abs(a - b) / np.where(scale > 0, scale, 1), 0))),
                                 a.shape)
            yield (f"{where}.{k}: {int(np.sum(bad))} of {a.size} entries differ; worst at {tuple(int(j) for j in i)}: "
                   f"{a[i]!r} -> {b[i]!r} (relative {_rel(float(a[i]), float(b[i])):.3g})")


def compare_files(ref_file: Path, new_file: Path, *, rtol: float, atol: float = 0.0,
                  where: str | None = None) -> list[str]:
    """All differences between the tables of two ``tables.json`` files."""
    ref, new = (json.loads(p.read_text(encoding="utf-8")) for p in (ref_file, new_file))
    return list(compare_values(ref.get("tables"), new.get("tables"), where or ref_file.parent.name,
                               rtol=rtol, atol=atol))


def compare_roots(ref_root: Path, new_root: Path, *, rtol: float, atol: float = 0.0,
                  designs: bool = False) -> tuple[list[str], int]:
    """All differences between the results roots; returns (differences, number of tables.json compared)."""
    out: list[str] = []
    n = 0
    for ref_file in sorted(ref_root.glob("*/tables.json")):
        exp = ref_file.parent.name
        new_file = new_root / exp / "tables.json"
        if not new_file.exists():
            out.append(f"{exp}: tables.json missing in {new_root}")
            continue
        n += 1
        out += compare_files(ref_file, new_file, rtol=rtol, atol=atol, where=exp)
        if designs:
            for npz in sorted((ref_file.parent / "designs").glob("*/controller.npz")):
                other = new_root / exp / "designs" / npz.parent.name / "controller.npz"
                if not other.exists():
                    out.append(f"{exp}: design {npz.parent.name} missing in {new_root}")
                    continue
                with np.load(npz) as a, np.load(other) as b:
                    out += compare_arrays(dict(a), dict(b), f"{exp}.designs.{npz.parent.name}", rtol=rtol, atol=atol)
    return out, n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference", type=Path, help="results root (or tables.json) of the reference run")
    ap.add_argument("new", type=Path, help="results root (or tables.json) of the run to check")
    ap.add_argument("--rtol", type=float, default=1e-9, help="relative tolerance (default 1e-9)")
    ap.add_argument("--atol", type=float, default=0.0, help="absolute tolerance (default 0)")
    ap.add_argument("--designs", action="store_true", help="also compare the stored controller matrices")
    args = ap.parse_args(argv)
    if args.reference.is_file() and args.new.is_file():
        if args.designs:
            ap.error("--designs needs two results roots")
        diffs, n = compare_files(args.reference, args.new, rtol=args.rtol, atol=args.atol), 1
    else:
        diffs, n = compare_roots(args.reference, args.new, rtol=args.rtol, atol=args.atol, designs=args.designs)
    if n == 0:
        print(f"no <experiment>/tables.json under {args.reference}")
        return 2
    for d in diffs:
        print(d)
    print(f"{n} tables.json compared (rtol {args.rtol:g}, atol {args.atol:g}"
          f"{', designs too' if args.designs else ''}): {len(diffs)} difference(s)")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
