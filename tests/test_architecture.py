"""The layers of the code base (README, Architecture): read from the source with ``ast``.

* every folder imports only its own layer and the layers below it in :data:`LAYERS` (the
  one table of the layer order, which README's Architecture quotes line for line); the
  layers marked "nothing" import no other package of ours;
* no import cycle among the project's modules, counting imports inside functions and
  ``TYPE_CHECKING`` blocks;
* the core (``tlp_env`` without its command line ``tlp_env.cli``) imports neither
  ``logging_tools`` nor ``agents``; nothing imports the command line;
* no source module is longer than 500 lines.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("tlp_env", "logging_tools", "agents")
MAX_LINES = 500

#: The layers, bottom first: (package, what it may import of ours, what it holds). "below":
#: its own layer and the ones before it in this table; "nothing": its own package only.
#: The package ``tlp_env`` is the root ``__init__`` alone (the public names); a module
#: belongs to the longest package of this table that contains it.
LAYERS: tuple[tuple[str, str, str], ...] = (
    ("tlp_env.base", "nothing", "number checks, output paths, file writes, progress, version"),
    ("tlp_env.physics", "nothing", "numba kernels and their array layout: arrays in, arrays out"),
    ("tlp_env.params", "below", "frozen SI parameter groups, TLPConfig, the named presets"),
    ("tlp_env.sea", "below", "sea states, spectra, waves, current, wind, gusts, drift, climate"),
    ("tlp_env.model", "below", "set-up of params + sea into kernel arrays; simulate()"),
    ("tlp_env.env", "below", "the Gymnasium env: tasks v0/v1/v2, rendering, ids, registration"),
    ("tlp_env.campaign", "below", "Monte Carlo and grid campaigns on the model"),
    ("tlp_env", "below", "the public names (loaded lazily) and the registration of the ids"),
    ("logging_tools", "below", "MCAP telemetry: recorder, reader, recovery, replay"),
    ("agents", "below", "controllers, training and evaluation of agents"),
    ("tlp_env.cli", "below", "the tlp command line: imports any layer, nothing imports it"),
)


def layer_of(module: str) -> int:
    """Index in :data:`LAYERS` of the package that holds ``module``."""
    best = None
    for index, (package, _, _) in enumerate(LAYERS):
        if module == package or (package != "tlp_env" and module.startswith(package + ".")):
            if best is None or len(package) > len(LAYERS[best][0]):
                best = index
    if best is None:
        raise AssertionError(f"{module} is in no layer of LAYERS: a loose module or a new "
                             "folder (add it to the table and to README's Architecture)")
    return best


def layer_table() -> str:
    """:data:`LAYERS` as README's Architecture shows it (one line per layer, bottom first)."""
    width = max(len(package) for package, _, _ in LAYERS)
    return "\n".join(f"{i:>2}  {package:<{width}}  {imports:<7}  {what}"
                      for i, (package, imports, what) in enumerate(LAYERS, 1))


def _modules() -> dict[str, Path]:
    out = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """Project modules imported anywhere in the module (resolved to known module names)."""
    tree = ast.parse(path.read_text())
    is_package = path.name == "__init__.py"
    found: set[str] = set()

    def resolve(target: str) -> str | None:
        while target and target not in known:
            target = target.rpartition(".")[0]
        return target or None

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                hit = resolve(alias.name)
                if hit:
                    found.add(hit)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")
                if not is_package:
                    base = base[:-1]
                base = base[: len(base) - (node.level - 1)]
                module = ".".join([*base, node.module] if node.module else base)
            else:
                module = node.module or ""
            for alias in node.names:
                hit = resolve(f"{module}.{alias.name}") or resolve(module)
                if hit:
                    found.add(hit)
    found.discard(name)
    return found


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    known = set(mods)
    graph = {name: _imports(name, path, known) for name, path in mods.items()}
    # a package's __init__ importing its own submodules is not a dependency on the parent
    return {name: {d for d in deps if not name.startswith(d + ".")} for name, deps in
            graph.items()}


def test_folders_import_downward_only():
    """An import of a module in a later layer than the importer's (an upward import), or
    of another package by a layer marked "nothing", fails; every module has a layer."""
    mods = _modules()
    known = set(mods)
    bad = []
    for name, path in mods.items():
        own = layer_of(name)
        for dep in _imports(name, path, known):
            if name.startswith(dep + ".") and dep != "tlp_env":
                continue  # a module of a package importing its parent package's names
            target = layer_of(dep)
            if target > own or (LAYERS[own][1] == "nothing" and target != own):
                bad.append(f"{name} ({LAYERS[own][0]}) imports {dep} ({LAYERS[target][0]})")
    assert not bad, "imports against the layer order of LAYERS:\n" + "\n".join(bad)


def test_lazy_public_names_point_downward():
    """``tlp_env``'s public names are strings (PEP 562), invisible to the import graph:
    each must name a module of a layer below the root package's."""
    import tlp_env

    root = layer_of("tlp_env")
    for public, (module, _) in tlp_env._LAZY.items():
        assert layer_of("tlp_env" + module) < root, (public, module)


def test_layer_order_rejects_an_upward_import(tmp_path):
    """The check above can fail: a physics kernel importing the configuration, and a sea
    module importing the model set-up, are reported."""
    physics = tmp_path / "kernel.py"
    physics.write_text("from ..params.config import TLPConfig\n")
    sea = tmp_path / "state.py"
    sea.write_text("from tlp_env.model import build\n")
    known = {"tlp_env.params.config", "tlp_env.model.build", "tlp_env.model"}
    deps = _imports("tlp_env.physics.kernel", physics, known)
    assert deps == {"tlp_env.params.config"}
    assert layer_of("tlp_env.params.config") != layer_of("tlp_env.physics.kernel")
    assert LAYERS[layer_of("tlp_env.physics.kernel")][1] == "nothing"
    (dep,) = _imports("tlp_env.sea.state", sea, known)
    assert layer_of(dep) > layer_of("tlp_env.sea.state")


def test_readme_quotes_the_layer_table():
    """README's Architecture shows :data:`LAYERS` line for line, so it cannot drift."""
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Architecture", 1)[1].split("\n## ", 1)[0]
    blocks = section.split("```")
    assert len(blocks) >= 3, "README's Architecture has no code block"
    assert blocks[1].strip("\n") == layer_table(), \
        "README's Architecture table differs from tests/test_architecture.py's LAYERS:\n" + \
        layer_table()


def test_no_import_cycles():
    graph = _graph()
    sys.setrecursionlimit(10_000)
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph.get(node, ())):
            if state.get(dep) == 1:
                cycles.append([*stack[stack.index(dep):], dep])
            elif dep not in state:
                visit(dep, stack)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    assert not cycles, "import cycles:\n" + "\n".join(" -> ".join(c) for c in cycles)


def test_core_imports_neither_telemetry_nor_agents_and_nothing_imports_the_cli():
    graph = _graph()
    for name, deps in graph.items():
        if name.startswith("tlp_env") and not name.startswith("tlp_env.cli"):
            bad = {d for d in deps if d.startswith(("logging_tools", "agents", "tlp_env.cli"))}
            assert not bad, f"{name} imports {sorted(bad)}"
        if not name.startswith("tlp_env.cli"):
            assert not any(d.startswith("tlp_env.cli") for d in deps), \
                f"{name} imports the command line"


def test_no_source_module_over_600_lines():
    long = {str(p.relative_to(ROOT)): n for p in _modules().values()
            if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines: {long}"


def test_no_public_function_is_replaced_by_a_submodule():
    """Importing a submodule sets the package attribute of its name: a public function of
    the same name (a lazily loaded one) would then be replaced by the module. Import every
    submodule, then check that the public names are still what the package exports."""
    import importlib
    import pkgutil
    import types

    pytest = __import__("pytest")
    for package in PACKAGES:
        pkg = importlib.import_module(package)
        for info in pkgutil.walk_packages(pkg.__path__, f"{package}."):
            if info.name.endswith("__main__"):
                continue
            try:
                importlib.import_module(info.name)
            except ImportError:  # an optional extra that is not installed
                continue
        for name in getattr(pkg, "__all__", ()):
            value = getattr(pkg, name)
            if isinstance(value, types.ModuleType) and name not in ("presets",):
                pytest.fail(f"{package}.{name} is the module, not the public object")
