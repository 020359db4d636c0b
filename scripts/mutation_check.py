#!/usr/bin/env python3
"""A small mutation check: does some test fail when a line of the code is changed?

    .venv/bin/python scripts/mutation_check.py solver/task/edge_band.py --tests tests/test_task_machine.py
    .venv/bin/python scripts/mutation_check.py server/summary.py --tests tests/server tests/analysis/test_analysis_measures.py \
        --timeout 120 --json mutants.json

For each FILE it makes mutants, one change each, found by walking the file's syntax tree:
comparison operators turned to their boundary or negated twin (< <=, > >=, == !=, in / not in,
is / is not), arithmetic + - * / swapped, ``and``/``or`` swapped, a ``not`` dropped, numeric
constants changed (int n -> n + 1, float x -> 2x, 0.0 -> 1.0) and True/False flipped, and whole
statements (assignments, calls, returns, raises) replaced by ``pass``. Docstrings, strings and lines
marked ``# no mutate`` are left alone. Each mutant is written into a private copy of the checkout
(its committed HEAD, so the checkout itself is never touched) and the ``--tests`` run there
(``pytest -x -q``) with ``--timeout`` seconds; a mutant is *killed* when they fail or time out, and
*survives* when they pass. Survivors are printed with their line: each is a behaviour no test checks
(or an equivalent change that no test could see). Not run in CI: a few seconds per mutant.

``--in-process`` runs every mutant in this one process instead (scripts/mutation_inprocess.py swaps
the mutated code into the loaded module; pytest.main per mutant): ~2 s a mutant rather than a fresh
interpreter's imports, for files without numba kernels. It reads the checkout as it is: leave the
files alone while it runs (a rebase mid-run showed up as false kills: modules imported later were
the new versions).

Why not mutmut or cosmic-ray: mutmut 3 routes every function through trampolines, which numba's
@njit kernels (solver/kernels, solver/robot) cannot compile; this script changes the source text
only, so a mutated kernel compiles as itself.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

COMPARE_SWAPS = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq,
                 ast.NotEq: ast.Eq, ast.In: ast.NotIn, ast.NotIn: ast.In, ast.Is: ast.IsNot, ast.IsNot: ast.Is}
BINOP_SWAPS = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult}
DELETABLE = (ast.Assign, ast.AugAssign, ast.AnnAssign, ast.Expr, ast.Return, ast.Raise)


@dataclass
class Mutant:
    file: str
    line: int
    kind: str
    before: str
    after: str
    in_process: bool = True
    """False for a change at module or class level (a removed constant, a dataclass field): the
    in-process swap cannot apply it (other modules keep what they imported, dataclass code is
    generated), so --in-process skips it and says so; run those without --in-process."""
    outcome: str = ""
    seconds: float = 0.0
    killed_by: str = ""
    """The first failing test's summary line (``FAILED path::name - reason``)."""


def _segment(node: ast.AST) -> tuple[int, int, int, int]:
    return node.lineno, node.col_offset, node.end_lineno, node.end_col_offset


def _replace(source_lines: list[str], span: tuple[int, int, int, int], text: str) -> str:
    l0, c0, l1, c1 = span
    before = "".join(source_lines[: l0 - 1]) + source_lines[l0 - 1][:c0]
    after = source_lines[l1 - 1][c1:] + "".join(source_lines[l1:])
    return before + text + after


def _is_docstring(node: ast.AST) -> bool:
    return (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str))


def mutants_of(path: Path) -> list[tuple[Mutant, str]]:
    """Every mutant of ``path``: (description, mutated source)."""
    source = path.read_text()
    lines = source.splitlines(keepends=True)
    tree = ast.parse(source)
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    skip_lines = {i + 1 for i, text in enumerate(lines) if "# no mutate" in text}
    out: list[tuple[Mutant, str]] = []
    rel = str(path.relative_to(ROOT))

    def add(node: ast.AST, kind: str, new_text: str, span=None) -> None:
        span = span or _segment(node)
        if span[0] in skip_lines:
            return
        old_text = ast.get_source_segment(source, node) or ""
        if new_text == old_text:
            return
        mutated = _replace(lines, span, new_text)
        try:
            ast.parse(mutated)
        except SyntaxError:
            return
        stmt, child = node, node
        while not isinstance(stmt, ast.stmt):
            child, stmt = stmt, parents[stmt]
        decorator = child in getattr(stmt, "decorator_list", ())
        top = decorator or (isinstance(parents.get(stmt), (ast.Module, ast.ClassDef)) and not isinstance(
            stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)))
        out.append((Mutant(rel, span[0], kind, old_text.splitlines()[0][:120], new_text.splitlines()[0][:120],
                           in_process=not top), mutated))

    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            for i, op in enumerate(node.ops):
                swap = COMPARE_SWAPS.get(type(op))
                if swap is not None:
                    new = ast.Compare(left=node.left, ops=[*node.ops[:i], swap(), *node.ops[i + 1:]], comparators=node.comparators)
                    add(node, "compare", ast.unparse(new))
        elif isinstance(node, ast.BinOp) and type(node.op) in BINOP_SWAPS:
            add(node, "arithmetic", ast.unparse(ast.BinOp(left=node.left, op=BINOP_SWAPS[type(node.op)](), right=node.right)))
        elif isinstance(node, ast.BoolOp):
            other = ast.Or() if isinstance(node.op, ast.And) else ast.And()
            add(node, "boolean", ast.unparse(ast.BoolOp(op=other, values=node.values)))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            add(node, "not dropped", "(" + ast.unparse(node.operand) + ")")
        elif isinstance(node, ast.Constant) and not isinstance(parents.get(node), ast.Expr):
            v = node.value
            if isinstance(v, bool):
                add(node, "constant", repr(not v))
            elif isinstance(v, int):
                add(node, "constant", repr(v + 1))
            elif isinstance(v, float):
                add(node, "constant", repr(v * 2.0 if v != 0.0 else 1.0))
        if isinstance(node, DELETABLE) and not _is_docstring(node):
            add(node, "statement removed", "pass")
    out.sort(key=lambda m: (m[0].line, m[0].kind))  # ast.walk is breadth-first
    return out


def _copy_checkout(dest: Path) -> None:
    """The committed tree (``git archive HEAD``): edits in progress in the checkout cannot leak in."""
    archive = subprocess.run(["git", "archive", "--format=tar", "HEAD"], cwd=ROOT, capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)


_stamp = [time.time_ns()]


def _write_fresh(path: Path, text: str) -> None:
    """Write ``text`` with a modification time never used before: Python's .pyc and numba's cache
    key on (mtime, size), and two same-sized mutants written within one second would otherwise share
    a stale compiled copy."""
    path.write_text(text)
    _stamp[0] = max(_stamp[0] + 1_000_000_000, time.time_ns())
    os.utime(path, ns=(_stamp[0], _stamp[0]))


def run_tests(copy: Path, tests: list[str], timeout_s: float, extra: list[str], show: bool = False) -> tuple[str, float]:
    env = {**os.environ, "PYTHONPATH": str(copy), "PYTHONDONTWRITEBYTECODE": "1"}
    t0 = time.monotonic()
    try:
        done = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *extra, *tests],
                              cwd=copy, env=env, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return "killed (timeout)", time.monotonic() - t0
    if show and done.returncode != 0:
        print(done.stdout[-4000:], done.stderr[-2000:], sep="\n", file=sys.stderr)
    if done.returncode == 0:
        return "survived", time.monotonic() - t0
    if done.returncode in (1,):
        return "killed", time.monotonic() - t0
    return f"error (pytest exit {done.returncode})", time.monotonic() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("files", nargs="+", help="source files to mutate (paths in the checkout)")
    parser.add_argument("--tests", nargs="+", required=True, help="test files or node ids to run per mutant")
    parser.add_argument("--timeout", type=float, default=180.0, help="seconds per mutant's test run (default 180)")
    parser.add_argument("--lines", default=None, help="only mutants on lines A-B (e.g. 40-90)")
    parser.add_argument("--list", action="store_true", help="list the mutants and run nothing")
    parser.add_argument("--only-module-level", action="store_true",
                        help="only the module/class-level mutants (those --in-process skips)")
    parser.add_argument("--json", default=None, metavar="FILE", help="write every mutant and its outcome here")
    parser.add_argument("--pytest-arg", action="append", default=[], help="extra pytest argument (repeatable)")
    parser.add_argument("--in-process", action="store_true",
                        help="swap each mutant into this process and run pytest here (much faster; not for numba kernels)")
    args = parser.parse_args(argv)

    work = []
    for f in args.files:
        path = (ROOT / f).resolve()
        if not path.is_file():
            parser.error(f"{f} is not a file in the checkout")
        for mutant, text in mutants_of(path):
            if args.only_module_level and mutant.in_process:
                continue
            if args.lines:
                lo, hi = (int(x) for x in args.lines.split("-"))
                if not lo <= mutant.line <= hi:
                    continue
            work.append((mutant, text))
    if args.list:
        for m, _ in work:
            print(f"{m.file}:{m.line} {m.kind}: {m.before!r} -> {m.after!r}" + ("" if m.in_process else "  [module/class level]"))
        print(f"{len(work)} mutants")
        return 0

    if args.in_process:
        run_in_process(work, args)
    else:
        run_in_copies(work, args)
    survivors = [m for m in work if m[0].outcome == "survived"]
    killed = sum(m[0].outcome.startswith("killed") for m in work)
    skipped = sum(m[0].outcome.startswith("skipped") for m in work)
    print(f"\n{killed} killed, {len(survivors)} survived, {skipped} skipped, {len(work) - killed - len(survivors) - skipped} "
          f"errors of {len(work)} mutants")
    for m, _ in survivors:
        print(f"  SURVIVED {m.file}:{m.line} {m.kind}: {m.before!r} -> {m.after!r}")
    if args.json:
        Path(args.json).write_text(json.dumps([asdict(m) for m, _ in work], indent=1))
    return 0


def _report(i: int, n: int, mutant: Mutant) -> None:
    print(f"[{i}/{n}] {mutant.outcome:>16}  {mutant.file}:{mutant.line} {mutant.kind}: "
          f"{mutant.before!r} -> {mutant.after!r} ({mutant.seconds:.0f} s)", flush=True)


def run_in_process(work, args) -> None:
    """Each mutant swapped into this process (scripts/mutation_inprocess.py); pytest.main per mutant."""
    import contextlib
    import io

    import pytest

    sys.path[:0] = [str(ROOT), str(ROOT / "scripts")]
    os.chdir(ROOT)
    from mutation_inprocess import apply, module_name_of, undo

    last_failure = [""]

    def run(show: bool = False) -> int:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            code = int(pytest.main(["-x", "-q", "-p", "no:cacheprovider", "-o", f"timeout={int(args.timeout)}",
                                    *args.pytest_arg, *args.tests]))
        text = out.getvalue()
        last_failure[0] = next((line[:300] for line in text.splitlines() if line.startswith(("FAILED", "ERROR"))), "")
        if show and code != 0:
            print(text[-4000:], file=sys.stderr)
        return code

    for mutant, _ in work:  # loaded before the baseline, so every test sees the same module objects
        __import__(module_name_of(ROOT, ROOT / mutant.file))
    t0 = time.monotonic()
    code = run(show=True)
    print(f"baseline (no mutation): pytest exit {code} in {time.monotonic() - t0:.0f} s", flush=True)
    if code != 0:
        raise SystemExit("the tests do not pass unmutated; fix that first")
    for i, (mutant, text) in enumerate(work, 1):
        path = ROOT / mutant.file
        t0 = time.monotonic()
        if not mutant.in_process:
            mutant.outcome = "skipped (module/class level: run without --in-process)"
            _report(i, len(work), mutant)
            continue
        try:
            swap = apply(module_name_of(ROOT, path), path, text)
        except Exception as exc:  # noqa: BLE001 - the mutated module does not even load: an import would fail
            mutant.outcome, mutant.seconds = f"killed (load: {type(exc).__name__})", time.monotonic() - t0
            _report(i, len(work), mutant)
            continue
        try:
            code = run()
        finally:
            undo(swap)
        mutant.outcome = "survived" if code == 0 else ("killed" if code == 1 else f"error (pytest exit {code})")
        mutant.killed_by = last_failure[0]
        mutant.seconds = time.monotonic() - t0
        _report(i, len(work), mutant)


def run_in_copies(work, args) -> None:
    """Each mutant written into a private copy of the committed HEAD; pytest in a new process."""
    with tempfile.TemporaryDirectory(prefix="sdc-mutation-") as tmp:
        copy = Path(tmp)
        _copy_checkout(copy)
        baseline, secs = run_tests(copy, args.tests, args.timeout * 3, args.pytest_arg, show=True)
        print(f"baseline (no mutation): {baseline} in {secs:.0f} s", flush=True)
        if baseline != "survived":
            raise SystemExit("the tests do not pass unmutated; fix that first")
        for i, (mutant, text) in enumerate(work, 1):
            target = copy / mutant.file
            original = target.read_text()
            _write_fresh(target, text)
            try:
                mutant.outcome, mutant.seconds = run_tests(copy, args.tests, args.timeout, args.pytest_arg)
            finally:
                _write_fresh(target, original)
            _report(i, len(work), mutant)


if __name__ == "__main__":
    sys.exit(main())
