"""Constants of heavy modules, read from their source file without importing it (``ast``).

The help of ``tlp train`` and ``tlp evaluate`` states bounds and defaults that are defined
in modules whose import loads numpy or pydantic (``agents.algorithms``,
``agents.residual_limits``, ``agents.sea_states``). Reading the one definition from its file
keeps every ``tlp COMMAND --help`` free of those libraries (``tests/test_imports.py``)
without a second copy of the number. Only literal values are read: numbers, strings, tuples
of them, the names of other such constants of the same module and their sums
(``ALL_ALGORITHMS = ALGORITHMS + CONTRIB_ALGORITHMS``); anything else is refused, so a
constant that becomes computed fails the tests instead of going stale.
"""

from __future__ import annotations

import ast
import functools
import importlib.util
from pathlib import Path
from typing import Any

__all__ = ["source_constant"]


def source_constant(module: str, name: str) -> Any:
    """The value of the module-level constant ``name`` of ``module``, read from its source.

    Parameters
    ----------
    module : str
        Dotted name of the module that assigns the constant (not one that re-exports it),
        e.g. ``"agents.residual_limits"``. Its parent packages are imported (to find the
        file); the module itself is not.
    name : str
        The constant, e.g. ``"RESIDUAL_FILTER_MAX"``.

    Returns
    -------
    Any
        The value of its last top-level assignment (a number, a string or a tuple).

    Raises
    ------
    LookupError
        If the module has no source file or assigns no ``name`` at its top level.
    ValueError
        If the assigned value is not a literal, a tuple, a name of one or a sum of them.
    """
    return _evaluate(ast.Name(id=name), _assignments(module), module, ())


@functools.cache
def _assignments(module: str) -> dict[str, ast.expr]:
    """The top-level ``NAME = value`` (and ``NAME: type = value``) of ``module``'s file."""
    spec = importlib.util.find_spec(module)
    origin = getattr(spec, "origin", None)
    if origin is None or not origin.endswith(".py"):
        raise LookupError(f"{module}: no Python source file to read constants from")
    tree = ast.parse(Path(origin).read_text(encoding="utf-8"), filename=origin)
    found: dict[str, ast.expr] = {}
    for node in tree.body:
        if (isinstance(node, ast.Assign) and len(node.targets) == 1
                and isinstance(node.targets[0], ast.Name)):
            found[node.targets[0].id] = node.value
        elif (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)
              and node.value is not None):
            found[node.target.id] = node.value
    return found


def _evaluate(node: ast.expr, assigned: dict[str, ast.expr], module: str,
              seen: tuple[str, ...]) -> Any:
    if isinstance(node, ast.Name):
        if node.id in seen:
            raise ValueError(f"{module}.{node.id} refers to itself")
        if node.id not in assigned:
            raise LookupError(f"{module} assigns no top-level constant {node.id}")
        return _evaluate(assigned[node.id], assigned, module, (*seen, node.id))
    if isinstance(node, ast.Tuple):
        return tuple(_evaluate(item, assigned, module, seen) for item in node.elts)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return (_evaluate(node.left, assigned, module, seen)
                + _evaluate(node.right, assigned, module, seen))
    try:
        return ast.literal_eval(node)
    except ValueError:
        where = f"{module}.{seen[-1]}" if seen else module
        raise ValueError(f"{where} is not a literal ({ast.unparse(node)}): import the "
                         "module instead") from None
