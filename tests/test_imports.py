"""The import graph of ``mpac``: no cycle, and no module imports one in a layer above its own.

The layers, lowest first (a module may import its own layer and those below):

0. foundations: ``errors``, ``runio`` (atomic writes, provenance), ``networks``, ``returns``,
   ``rollout``, ``seeding``, ``tracking``, ``learners`` (which module trains each algo), the
   package itself;
1. ``envs``, and ``identity`` and ``runcheck`` (what decides a run, and whether its files are
   whole: they read the env registry, never torch);
2. ``objective``, ``evaluate`` (on networks and envs);
3. ``demos`` (demonstration files: networks, envs);
4. ``preferences`` (some read demonstrations);
5. ``config`` (validates names against the env and preference registries);
6. ``runfiles`` (a run's files) and ``learner`` (the interface and the shared evaluation);
7. learners: ``trainer``, ``peers``;
8. the run driver, ``run``;
9. ``plan`` (sweeps into cells: checks names against the registries and config);
10. command lines: ``train``, ``expert``, ``record``;
11. ``report`` (reads finished runs and the plan), above everything.

Imports inside functions count too: a lazy import is still a dependency. The one exception,
``LAZY_UPWARD``, is a command line living in a library module.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "mpac"

LAYERS = [
    [
        "mpac",
        "mpac.errors",
        "mpac.runio",
        "mpac.networks",
        "mpac.returns",
        "mpac.rollout",
        "mpac.seeding",
        "mpac.tracking",
        "mpac.learners",
    ],
    ["mpac.envs", "mpac.identity", "mpac.runcheck"],
    ["mpac.objective", "mpac.evaluate"],
    ["mpac.demos"],
    ["mpac.preferences"],
    ["mpac.config"],
    ["mpac.runfiles", "mpac.learner"],
    ["mpac.trainer", "mpac.peers"],
    ["mpac.run"],
    ["mpac.plan"],
    ["mpac.train", "mpac.expert", "mpac.record"],
    ["mpac.report"],
]

# ``python -m mpac.demos`` (its main()) composes an env config to roll a policy out.
LAZY_UPWARD = {("mpac.demos", "mpac.config")}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports(name: str) -> set[str]:
    """The ``mpac`` modules that module ``name`` imports, anywhere in its body."""
    found = set()
    for node in ast.walk(ast.parse(MODULES[name].read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{name}: use absolute imports"
            for alias in node.names:  # ``from mpac import train`` imports mpac.train
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: imports(name) for name in MODULES}


def layer(name: str) -> int:
    matches = [i for i, members in enumerate(LAYERS) for m in members
               if name == m or name.startswith(m + ".")]  # fmt: skip
    assert matches, f"{name} is in no layer: add it to LAYERS"
    return max(matches)  # the most specific: mpac.envs is layer 1, not the package's 0


def test_the_graph_is_read():
    assert "mpac.learners" in GRAPH["mpac.run"] or "mpac.learners" in GRAPH["mpac.train"]
    assert "mpac.train" in GRAPH["mpac.expert"]  # ``from mpac import train``
    assert {"mpac.learner", "mpac.runfiles"} <= GRAPH["mpac.run"]


def test_no_import_cycle():
    done: set[str] = set()

    def visit(name: str, path: list[str]) -> None:
        if name in path:
            cycle = path[path.index(name):] + [name]  # fmt: skip
            raise AssertionError("import cycle: " + " -> ".join(cycle))
        if name in done:
            return
        for other in sorted(GRAPH[name]):
            visit(other, [*path, name])
        done.add(name)

    for name in MODULES:
        visit(name, [])


def test_no_module_imports_a_layer_above_its_own():
    upward = [f"{a} (layer {layer(a)}) imports {b} (layer {layer(b)})"
              for a, targets in GRAPH.items() for b in sorted(targets)
              if layer(b) > layer(a) and (a, b) not in LAZY_UPWARD]  # fmt: skip
    assert not upward, "\n".join(upward)
