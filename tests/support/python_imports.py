"""What the workspace's Python modules import, for the layering checks: statically (every import
statement of a file, the lazy ones inside functions included) and dynamically (the modules imported
in a fresh interpreter in which some top-level packages are blocked)."""

import ast
import json
import subprocess
import sys
from pathlib import Path

_PROBE = """
import importlib, importlib.abc, json, sys
BLOCKED = {blocked!r}
class Block(importlib.abc.MetaPathFinder):
    attempts = []
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in BLOCKED:
            Block.attempts.append(name)
            raise ImportError('blocked by test: ' + name)
        return None
sys.meta_path.insert(0, Block())
failures = {{}}
for module in {modules!r}:
    try:
        importlib.import_module(module)
    except Exception as err:
        failures[module] = repr(err)
loaded = sorted(m for m in sys.modules if m.split('.')[0] in BLOCKED)
print(json.dumps({{"attempts": Block.attempts, "loaded": loaded, "failures": failures}}))
"""


def package_modules(package: str, folder: Path) -> list[tuple[str, Path]]:
    """(dotted module name, file) of every module under ``folder``, the directory of ``package``."""
    out = []
    for path in sorted(folder.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        parts = [p for p in path.relative_to(folder).with_suffix("").parts if p != "__init__"]
        out.append((".".join([package, *parts]), path))
    return out


def imported_modules(path: Path, module: str, members: bool = False) -> list[str]:
    """The absolute names of the modules the file's import statements name (relative ones resolved);
    ``members``: also ``X.y`` for each ``from X import y`` (``y`` may be a submodule of ``X``)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                out.append(".".join([*base, node.module] if node.module else base))
            else:
                out.append(node.module or "")
            if members and node.module and not node.level:
                out.extend(f"{node.module}.{alias.name}" for alias in node.names)
    return out


def import_with_blocked(modules: list[str], blocked: tuple[str, ...], env: dict[str, str]) -> dict:
    """Import the modules in a fresh interpreter (environment ``env``) in which importing any of the
    ``blocked`` top-level packages raises ImportError. Returns {"failures": {module: error},
    "attempts": [blocked names asked for], "loaded": [blocked modules in sys.modules at the end]}."""
    code = _PROBE.format(blocked=blocked, modules=modules)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])
