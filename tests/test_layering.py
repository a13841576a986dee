"""Where ground truth stops: the agent side never imports the simulator (the layering of the README's Layout)."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SIMULATOR = ("mujoco", "dm_env", "dm_control", "soccer.sim")
RULES = {
    "soccer/protocol": SIMULATOR + ("soccer.agent", "soccer.tools", "soccer.env"),
    "soccer/agent": SIMULATOR + ("soccer.tools", "soccer.env"),
    "localization": SIMULATOR + ("soccer",),
    "decision": SIMULATOR + ("soccer",),
}


def imported_modules(path: Path) -> set[str]:
    """Absolute names of every module a file imports (relative imports resolved)."""
    package = ".".join(path.relative_to(ROOT).with_suffix("").parts[:-1])
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            names.add(module)
            names.update(f"{module}.{a.name}" for a in node.names)
    return names


@pytest.mark.parametrize("folder", sorted(RULES))
def test_agent_side_imports_nothing_of_the_simulator(folder):
    files = sorted((ROOT / folder).rglob("*.py"))
    assert files
    for path in files:
        for name in imported_modules(path):
            bad = [b for b in RULES[folder] if name == b or name.startswith(b + ".")]
            assert not bad, f"{path.relative_to(ROOT)} imports {name}"


def test_importing_the_agent_side_loads_no_simulator():
    modules = [
        ".".join(p.relative_to(ROOT).with_suffix("").parts)
        for folder in RULES
        for p in sorted((ROOT / folder).rglob("*.py"))
        if p.name != "__main__.py"
    ]
    code = (
        f"import importlib, sys\nfor m in {modules!r}: importlib.import_module(m.removesuffix('.__init__'))\n"
        f"bad = sorted(m for m in sys.modules if m.split('.')[0] in ('mujoco', 'dm_env', 'dm_control') "
        f"or m.startswith('soccer.sim'))\nprint(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "[]", out.stdout
