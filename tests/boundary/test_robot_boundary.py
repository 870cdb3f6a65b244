"""The robot's boundary (DESIGN section 1a): perception, control and agents see only the robot.

No module of `meia.perception`, `meia.control` or `meia.agent` may import from `meia.sim`
anything but the plain types (`meia.sim.types`) and the robot interface (`meia.sim.robot_api`),
nor from `meia.eval` / `meia.cli` (which sit above and may read the simulator), nor touch the
world's ground truth by name.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import meia

ROOT = Path(meia.__file__).parent
GUARDED = ("perception", "control", "agent")
ALLOWED_SIM = {"meia.sim.types", "meia.sim.robot_api"}
FORBIDDEN_ABOVE = ("meia.eval", "meia.cli")
GROUND_TRUTH = ("check_goals", "world_state", "chairs_of", "world.occupancy(", "nav_grid(", "world.devices", "world.objects",
                "world.held", "world.robot", "describe_id", "items_on_table", "chairs_straight(", ".aabb(",
                "initial_ac", "CafeWorld")


def _modules():
    for pkg in GUARDED:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            yield path


def _imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append(node.module)
            out += [f"{node.module}.{a.name}" for a in node.names if node.module == "meia.sim" or node.module == "meia"]
    return out


def _code_without_docstrings(path: Path) -> str:
    """The module's source with docstrings and comments removed (they may name what the code avoids)."""
    src = path.read_text(encoding="utf-8")
    tree = ast.parse(src)
    lines = src.splitlines()
    drop = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant) \
                and isinstance(body[0].value.value, str):
            drop.update(range(body[0].lineno - 1, body[0].end_lineno))
    kept = [re.sub(r"#.*$", "", ln) for i, ln in enumerate(lines) if i not in drop]
    return "\n".join(kept)


@pytest.mark.parametrize("path", list(_modules()), ids=lambda p: str(p.relative_to(ROOT)))
def test_imports_only_types_and_robot_interface(path):
    for name in _imports(path):
        if name == "meia.sim" or name.startswith("meia.sim."):
            assert any(name == a or name.startswith(a + ".") for a in ALLOWED_SIM), f"{path.name} imports {name}"
        for above in FORBIDDEN_ABOVE:
            assert not (name == above or name.startswith(above + ".")), f"{path.name} imports {name} (a layer above)"


@pytest.mark.parametrize("path", list(_modules()), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_ground_truth_reads(path):
    code = _code_without_docstrings(path)
    hits = [t for t in GROUND_TRUTH if t in code]
    assert not hits, f"{path.relative_to(ROOT)} reads the simulator: {hits}"


def test_the_check_catches_a_violation(tmp_path):
    """The scanner itself: a module that reads the world's devices is caught."""
    bad = tmp_path / "bad.py"
    bad.write_text('"""Doc naming world.devices is fine."""\nfrom meia.sim.world import CafeWorld\n\n'
                   'def f(world):\n    return world.devices.lights\n')
    assert "meia.sim.world" in _imports(bad)
    code = _code_without_docstrings(bad)
    assert "world.devices" in code and "CafeWorld" in code
