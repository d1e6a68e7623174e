"""The import layers of comotion, read from the source with ``ast`` (docs/architecture.md#layers).

Every module under ``src/comotion`` is parsed (nothing is imported), its imports are collected
(absolute and relative, at module level and inside functions, resolved to module names) and
three rules are checked:

(a) no cycle between subpackages, and the base layer (``comotion``, ``comotion._errors``,
    ``comotion._fileio``, ``comotion._versions``, ``comotion.validation``, ``comotion.io``)
    imports no subpackage;
(b) no module imports a ``_private`` module or name of another subpackage, whether by
    ``from pkg import _name``, ``import pkg._mod`` or ``pkg._name`` on an imported package;
(c) the science subpackages import none of the application layers and their libraries;
(d) the built-in tasks (``comotion.tasks``) sit below the experiments, the report and the CLI,
    and the executive (``comotion.task``) imports no task: it finds tasks by entry point.

A *unit* is a subpackage (``comotion.dmp`` ...) or a top-level module; ``comotion.cli`` belongs
to the CLI unit ``_cli``. Each failure names the module, the line and the import statement.
The checker's own tests run it on small synthetic packages.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "comotion"
BASE_LAYER = frozenset({"", "_errors", "_fileio", "_versions", "validation", "io"})
UNIT_ALIASES = {"cli": "_cli"}
SCIENCE = frozenset({"dmp", "coupling", "interaction", "analysis", "spatial", "gaze"})
SCIENCE_FORBIDDEN = (
    "matplotlib",
    "typer",
    "mujoco",
    "comotion.experiments",
    "comotion.sim",
    "comotion.robot",
    "comotion.task",
    "comotion.report",
    "comotion._cli",
    "comotion.cli",
)
BASE = "base"
LAYERED = {  # unit -> the units above it, which it must not import
    "tasks": ("experiments", "report", "_cli"),
    "task": ("tasks", "experiments", "report", "_cli"),
}


@dataclass(frozen=True)
class Import:
    """One imported module or name, as written in one module's source.

    ``target`` is the imported module, resolved to its full name (for ``from pkg import sub``
    where ``pkg.sub`` is a module of the package, ``pkg.sub``); ``name`` is the imported name of
    a ``from`` import that is not a module (``None`` otherwise); ``via`` is a private attribute
    read on an imported module (``pkg._kernels`` after ``import pkg``), ``None`` for imports.
    """

    module: str
    line: int
    statement: str
    target: str
    name: str | None = None
    via: str | None = None

    def where(self) -> str:
        return f"{self.module}, line {self.line}: `{self.statement}`"


@dataclass(frozen=True)
class SourceModule:
    name: str
    path: Path
    is_package: bool


def discover_modules(root: Path, package: str) -> dict[str, SourceModule]:
    """Every ``.py`` file of ``root/package`` by its dotted module name."""
    modules = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        modules[".".join(parts)] = SourceModule(".".join(parts), path, is_package)
    return modules


def _resolve_from(module: SourceModule, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    parts = module.name.split(".")
    if not module.is_package:
        parts = parts[:-1]
    parts = parts[: len(parts) - (node.level - 1)]
    return ".".join([*parts, node.module] if node.module else parts)


def _statement_text(source: str, node: ast.stmt) -> str:
    return " ".join((ast.get_source_segment(source, node) or "").split())


def _imports_of(module: SourceModule, known: set[str]) -> list[Import]:
    source = module.path.read_text(encoding="utf-8")
    tree = ast.parse(source, filename=str(module.path))
    found: list[Import] = []
    bound: dict[str, str] = {}  # local name -> module it refers to
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            text = _statement_text(source, node)
            for alias in node.names:
                found.append(Import(module.name, node.lineno, text, alias.name))
                if alias.asname:
                    bound[alias.asname] = alias.name
                else:
                    head = alias.name.split(".")[0]
                    bound[head] = head
        elif isinstance(node, ast.ImportFrom):
            text = _statement_text(source, node)
            base = _resolve_from(module, node)
            for alias in node.names:
                submodule = f"{base}.{alias.name}"
                if submodule in known:
                    found.append(Import(module.name, node.lineno, text, submodule))
                    bound[alias.asname or alias.name] = submodule
                else:
                    found.append(Import(module.name, node.lineno, text, base, alias.name))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _is_private(node.attr):
            written = _dotted(node.value)
            if written and written.split(".")[0] in bound:
                head, _, rest = written.partition(".")
                target = ".".join(filter(None, [bound[head], rest]))
                if target in known:
                    text = f"{written}.{node.attr}"
                    found.append(Import(module.name, node.lineno, text, target, via=node.attr))
    return found


def _dotted(node: ast.expr) -> str | None:
    """``a.b.c`` for a chain of attribute reads on a name, else None."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        inner = _dotted(node.value)
        return f"{inner}.{node.attr}" if inner else None
    return None


def collect_imports(root: Path, package: str = PACKAGE) -> list[Import]:
    """All imports of every module of ``root/package``, in module then line order."""
    modules = discover_modules(root, package)
    known = set(modules)
    imports = [imp for module in modules.values() for imp in _imports_of(module, known)]
    return sorted(imports, key=lambda imp: (imp.module, imp.line, imp.target, imp.name or ""))


def unit_of(module: str, package: str = PACKAGE) -> str | None:
    """The unit a module belongs to: a subpackage name, ``base``, or None outside the package."""
    parts = module.split(".")
    if parts[0] != package:
        return None
    top = parts[1] if len(parts) > 1 else ""
    if top in BASE_LAYER:
        return BASE
    return UNIT_ALIASES.get(top, top)


def _is_private(part: str) -> bool:
    return part.startswith("_") and not (part.startswith("__") and part.endswith("__"))


def _cross_unit(imports: list[Import], package: str) -> list[tuple[Import, str, str]]:
    edges = []
    for imp in imports:
        source, target = unit_of(imp.module, package), unit_of(imp.target, package)
        if target is not None and source != target:
            edges.append((imp, source, target))
    return edges


def _strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components of ``graph``, each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in sorted(graph.get(node, ())):
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            components.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return components


def find_cycles(imports: list[Import], package: str = PACKAGE) -> list[str]:
    """One message per import that closes a cycle between units, or leaves the base layer."""
    edges = [(imp, s, t) for imp, s, t in _cross_unit(imports, package) if imp.via is None]
    messages = [
        f"{imp.where()} imports {imp.target}: the base layer imports no subpackage ({target})"
        for imp, source, target in edges
        if source == BASE
    ]
    graph: dict[str, set[str]] = defaultdict(set)
    for _, source, target in edges:
        if BASE not in (source, target):
            graph[source].add(target)
    for component in _strongly_connected(graph):
        if len(component) < 2:
            continue
        members = set(component)
        cycle = " <-> ".join(component)
        messages += [
            f"{imp.where()} imports {imp.target}: {source} -> {target} closes a cycle ({cycle})"
            for imp, source, target in edges
            if source in members and target in members
        ]
    return _unique(messages)


def find_private_imports(imports: list[Import], package: str = PACKAGE) -> list[str]:
    """One message per import of another subpackage's ``_private`` module or name."""
    messages = []
    for imp, _, target in _cross_unit(imports, package):
        if target == BASE:
            continue
        if imp.via is not None:  # the import itself is checked on its own line
            private = [imp.via]
        else:
            names = [*imp.target.split(".")[2:], *([imp.name] if imp.name else [])]
            private = [part for part in names if _is_private(part)]
        if private:
            messages.append(f"{imp.where()} reaches {private[0]!r}, private to comotion.{target}")
    return _unique(messages)


def find_forbidden_science_imports(
    imports: list[Import], package: str = PACKAGE, science: frozenset[str] = SCIENCE
) -> list[str]:
    """One message per import of an application layer or library from a science subpackage."""
    messages = []
    for imp in imports:
        if unit_of(imp.module, package) not in science or imp.via is not None:
            continue
        for forbidden in SCIENCE_FORBIDDEN:
            if imp.target == forbidden or imp.target.startswith(forbidden + "."):
                unit = unit_of(imp.module, package)
                messages.append(f"{imp.where()} imports {forbidden} into science unit {unit}")
                break
    return _unique(messages)


def find_upward_imports(imports: list[Import], package: str = PACKAGE,
                        layered: dict[str, tuple[str, ...]] = LAYERED) -> list[str]:
    """One message per import of a layer above the importing unit (by ``layered``)."""
    messages = []
    for imp, source, target in _cross_unit(imports, package):
        if imp.via is None and target in layered.get(source, ()):
            messages.append(f"{imp.where()} imports comotion.{target}, a layer above {source}")
    return _unique(messages)


def _report(messages: list[str]) -> str:
    return f"{len(messages)} violation(s):\n" + "\n".join(messages)


def _unique(messages: list[str]) -> list[str]:
    """Messages once each, in order (one statement may import several names)."""
    return list(dict.fromkeys(messages))


# --- the rules, on comotion itself ----------------------------------------------------------


@pytest.fixture(scope="module")
def comotion_imports() -> list[Import]:
    return collect_imports(SRC)


def test_every_module_of_comotion_is_read(comotion_imports):
    modules = discover_modules(SRC, PACKAGE)
    assert len(modules) == len(list((SRC / PACKAGE).rglob("*.py")))
    assert {"comotion", "comotion.dmp", "comotion.cli", "comotion.validation"} <= set(modules)
    assert {imp.module for imp in comotion_imports} <= set(modules)
    units = {(unit_of(imp.module), unit_of(imp.target)) for imp in comotion_imports}
    assert {("coupling", "dmp"), ("experiments", "sim"), ("_cli", "experiments")} <= units


def test_no_cycle_between_subpackages(comotion_imports):
    messages = find_cycles(comotion_imports)
    assert not messages, _report(messages)


def test_no_private_import_from_another_subpackage(comotion_imports):
    messages = find_private_imports(comotion_imports)
    assert not messages, _report(messages)


def test_science_subpackages_import_no_application_layer(comotion_imports):
    messages = find_forbidden_science_imports(comotion_imports)
    assert not messages, _report(messages)


def test_tasks_sit_below_the_experiments_and_the_executive_imports_no_task(comotion_imports):
    units = {(unit_of(imp.module), unit_of(imp.target)) for imp in comotion_imports}
    assert {("experiments", "tasks"), ("tasks", "task"), ("tasks", "sim")} <= units
    messages = find_upward_imports(comotion_imports)
    assert not messages, _report(messages)


def test_reports_an_import_of_a_layer_above(tmp_path):
    files = dict(CLEAN)
    files["tasks/__init__.py"] = "from ..experiments import run\nfrom ..sim import Plant\n"
    files["experiments/__init__.py"] = "def run():\n    pass\n"
    messages = find_upward_imports(collect_imports(_write_package(tmp_path, files)))
    assert messages == [
        "comotion.tasks, line 1: `from ..experiments import run` imports comotion.experiments,"
        " a layer above tasks"]


# --- the checker itself, on synthetic packages -----------------------------------------------


def _write_package(root: Path, files: dict[str, str]) -> Path:
    for relative, text in files.items():
        path = root / "comotion" / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root


CLEAN = {
    "__init__.py": "from ._errors import Boom\n",
    "_errors.py": "class Boom(Exception):\n    pass\n",
    "validation.py": "from ._errors import Boom\n",
    "dmp/__init__.py": "from ._core import DMP\n",
    "dmp/_core.py": "import numpy as np\nfrom .._errors import Boom\nfrom ..validation import x\n",
    "coupling/__init__.py": "from ._terms import Term\n",
    "coupling/_terms.py": "from ..dmp import DMP\nfrom . import _helpers\nfrom ._helpers import _h",
    "coupling/_helpers.py": "def _h():\n    pass\n",
    "sim/__init__.py": "from ..coupling import Term\nimport mujoco\n",
    "sim/mujoco/__init__.py": "from .._plant import Plant\nfrom ...dmp import DMP\n",
    "sim/_plant.py": "class Plant:\n    pass\n",
    "cli.py": "import typer\nfrom ._cli import group\n",
    "_cli/__init__.py": "from ..sim import Plant\n",
}


def test_resolves_relative_imports_to_module_names(tmp_path):
    imports = collect_imports(_write_package(tmp_path, CLEAN))
    targets = {(imp.module, imp.target, imp.name) for imp in imports if imp.via is None}
    assert ("comotion.sim.mujoco", "comotion.sim._plant", "Plant") in targets
    assert ("comotion.sim.mujoco", "comotion.dmp", "DMP") in targets
    assert ("comotion.dmp", "comotion.dmp._core", "DMP") in targets
    assert ("comotion.coupling._terms", "comotion.coupling._helpers", None) in targets
    assert ("comotion.coupling._terms", "comotion.coupling._helpers", "_h") in targets
    assert ("comotion.dmp._core", "comotion._errors", "Boom") in targets
    assert ("comotion.cli", "comotion._cli", "group") in targets
    assert ("comotion.dmp._core", "numpy", None) in targets


def test_clean_package_passes_every_rule(tmp_path):
    imports = collect_imports(_write_package(tmp_path, CLEAN))
    assert find_cycles(imports) == []
    assert find_private_imports(imports) == []
    assert find_forbidden_science_imports(imports) == []


def test_reports_a_cycle_with_module_line_and_import(tmp_path):
    files = dict(CLEAN)
    files["dmp/_core.py"] = "import numpy as np\n\n\ndef f():\n    from ..coupling import Term\n"
    imports = collect_imports(_write_package(tmp_path, files))
    messages = find_cycles(imports)
    assert messages == [
        "comotion.coupling._terms, line 1: `from ..dmp import DMP` imports comotion.dmp: "
        "coupling -> dmp closes a cycle (coupling <-> dmp)",
        "comotion.dmp._core, line 5: `from ..coupling import Term` imports comotion.coupling: "
        "dmp -> coupling closes a cycle (coupling <-> dmp)",
    ]


def test_reports_a_longer_cycle_and_only_its_edges(tmp_path):
    files = dict(CLEAN)
    files["dmp/_core.py"] = "from comotion._cli import group\n"
    messages = find_cycles(collect_imports(_write_package(tmp_path, files)))
    assert len(messages) == 5  # dmp -> _cli -> sim -> coupling -> dmp, and sim -> dmp
    assert all("(_cli <-> coupling <-> dmp <-> sim)" in message for message in messages)
    assert (
        "comotion.dmp._core, line 1: `from comotion._cli import group` imports comotion._cli: "
        "dmp -> _cli closes a cycle (_cli <-> coupling <-> dmp <-> sim)"
    ) in messages


def test_reports_the_base_layer_importing_a_subpackage(tmp_path):
    files = dict(CLEAN)
    files["validation.py"] = "from ._errors import Boom\nfrom .dmp import DMP\n"
    messages = find_cycles(collect_imports(_write_package(tmp_path, files)))
    assert messages == [
        "comotion.validation, line 2: `from .dmp import DMP` imports comotion.dmp: "
        "the base layer imports no subpackage (dmp)"
    ]


def test_reports_private_modules_names_and_attributes_of_another_subpackage(tmp_path):
    files = dict(CLEAN)
    files["sim/_plant.py"] = (
        "from ..coupling._helpers import helper\n"
        "from ..coupling import _helpers\n"
        "from ..dmp import _secret\n"
        "import comotion.dmp as dmp_package\n"
        "x = dmp_package._core.DMP\n"
        "from ..dmp import *\n"
        "import comotion.coupling\n"
        "y = comotion.coupling._terms.Term\n"
    )
    messages = find_private_imports(collect_imports(_write_package(tmp_path, files)))
    assert messages == [
        "comotion.sim._plant, line 1: `from ..coupling._helpers import helper` "
        "reaches '_helpers', private to comotion.coupling",
        "comotion.sim._plant, line 2: `from ..coupling import _helpers` "
        "reaches '_helpers', private to comotion.coupling",
        "comotion.sim._plant, line 3: `from ..dmp import _secret` "
        "reaches '_secret', private to comotion.dmp",
        "comotion.sim._plant, line 5: `dmp_package._core` reaches '_core', private to comotion.dmp",
        "comotion.sim._plant, line 8: `comotion.coupling._terms` "
        "reaches '_terms', private to comotion.coupling",
    ]


def test_reports_application_layers_imported_by_science(tmp_path):
    files = dict(CLEAN)
    files["coupling/_terms.py"] = (
        "from ..dmp import DMP\n"
        "import matplotlib.pyplot as plt\n"
        "from ..sim.mujoco import x\n"
        "from comotion import experiments\n"
        "import mujoco_helpers\n"
    )
    files["experiments/__init__.py"] = ""
    messages = find_forbidden_science_imports(collect_imports(_write_package(tmp_path, files)))
    assert messages == [
        "comotion.coupling._terms, line 2: `import matplotlib.pyplot as plt` "
        "imports matplotlib into science unit coupling",
        "comotion.coupling._terms, line 3: `from ..sim.mujoco import x` "
        "imports comotion.sim into science unit coupling",
        "comotion.coupling._terms, line 4: `from comotion import experiments` "
        "imports comotion.experiments into science unit coupling",
    ]


def _edge(source: str, target: str) -> Import:
    return Import(f"comotion.{source}", 1, f"from ..{target} import x", f"comotion.{target}", "x")


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), max_size=20),
    st.integers(0, 6),
    st.integers(0, 6),
)
def test_cycles_are_found_exactly_when_an_edge_points_back_up(pairs, back_from, back_to):
    units = [f"u{i}" for i in range(7)]
    downward = [_edge(units[max(a, b)], units[min(a, b)]) for a, b in pairs if a != b]
    assert find_cycles(downward) == []  # edges only from higher to lower index: a DAG
    if back_from >= back_to:
        return
    reachable = {back_to}
    for _ in units:  # back_to reaches back_from along downward edges?
        reachable |= {int(e.target[-1]) for e in downward if int(e.module[-1]) in reachable}
    messages = find_cycles([*downward, _edge(units[back_from], units[back_to])])
    assert bool(messages) == (back_from in reachable)
