"""The house layout: a test file per public module; notebooks and tests keep to public names."""

import ast
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "tpskin"


def _public_modules():
    names = [p.stem for p in PACKAGE.glob("*.py") if not p.stem.startswith("_")]
    names += [
        p.parent.name for p in PACKAGE.glob("*/__init__.py") if not p.parent.name.startswith("_")
    ]
    return sorted(names)


def test_every_public_module_has_its_test_file():
    missing = [
        name for name in _public_modules() if not (ROOT / "tests" / f"test_{name}.py").exists()
    ]
    assert not missing, f"no tests/test_<module>.py for: {missing}"
    for internal in ("_validate", "_geometry"):
        assert (ROOT / "tests" / f"test{internal}.py").exists()


# tpskin._x, tpskin.off._x, from tpskin... import _x: a private name used from outside the package
_PRIVATE_USE = re.compile(
    r"\btpskin(?:\.[A-Za-z]\w*)*\._[A-Za-z]\w*|\bfrom\s+tpskin[\w.]*\s+import\s+[^\n#]*\b_[A-Za-z]\w*"
)


def test_private_use_pattern_catches_what_it_should():
    for text in (
        "tpskin.normals._vertex_normals_loop(v, f)",
        "tpskin._fast.skinning",
        "from tpskin.off import _parse",
        "from tpskin import read_off, _validate",
    ):
        assert _PRIVATE_USE.search(text), text
    for text in (
        "tpskin.vertex_normals_loop(v, f)",
        "from tpskin.checks import check",
        "tpskin.__version__",
    ):
        assert not _PRIVATE_USE.search(text), text


def test_no_notebook_calls_a_private_tpskin_name():
    found = []
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        for i, cell in enumerate(json.loads(path.read_text())["cells"]):
            if cell["cell_type"] == "code":
                found += [(path.name, i, m) for m in _PRIVATE_USE.findall("".join(cell["source"]))]
    assert not found, f"notebooks use private tpskin names (cell index, name): {found}"


def _private_uses_of_public_modules(tree):
    """``(line, text)`` of each ``_name`` taken from a public tpskin module in a test's syntax tree."""
    public = set(_public_modules())
    aliases = {}  # local name -> dotted public module
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                if parts[0] == "tpskin" and not any(p.startswith("_") for p in parts):
                    aliases[a.asname or parts[0]] = a.name if a.asname else "tpskin"
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "tpskin":
            parts = node.module.split(".")
            if any(p.startswith("_") for p in parts):
                continue  # an internal module: testing it directly is allowed
            for a in node.names:
                folder = PACKAGE.joinpath(*parts[1:])
                internal_module = (folder / f"{a.name}.py").exists() or (folder / a.name).is_dir()
                if a.name.startswith("_") and not internal_module:
                    found.append((node.lineno, f"from {node.module} import {a.name}"))
                elif len(parts) == 1 and a.name in public:
                    aliases[a.asname or a.name] = f"tpskin.{a.name}"
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
        ):
            base = node.value
            dotted = []
            while isinstance(base, ast.Attribute):
                dotted.insert(0, base.attr)
                base = base.value
            if (
                isinstance(base, ast.Name)
                and base.id in aliases
                and not any(p.startswith("_") for p in dotted)
            ):
                found.append((node.lineno, ".".join([base.id, *dotted, node.attr])))
    return found


def test_the_scan_finds_private_names_through_aliases():
    code = "from tpskin import off as m\nimport tpskin.checks as c\nm._parse(1)\nc._fmt\nfrom tpskin.viewer import _x\n"
    found = sorted(text for _, text in _private_uses_of_public_modules(ast.parse(code)))
    assert found == ["c._fmt", "from tpskin.viewer import _x", "m._parse"]
    allowed = (
        "from tpskin.viewer import _trame_internals\nfrom tpskin import _geometry as g\n"
        "import tpskin._fast.skinning as k\ng._x\nk._y\nobj._private\n"
    )
    assert _private_uses_of_public_modules(ast.parse(allowed)) == []


def test_no_test_reaches_for_a_private_name_inside_a_public_module():
    found = []
    for path in sorted((ROOT / "tests").glob("*.py")):
        found += [
            (path.name, line, text)
            for line, text in _private_uses_of_public_modules(ast.parse(path.read_text()))
        ]
    assert not found, f"tests use private names of public tpskin modules: {found}"


def test_no_private_name_crosses_between_modules_of_the_package():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level and node.module:
                if any(part.startswith("_") for part in node.module.split(".")):
                    continue  # from an internal module: that is what they are for
                found += [
                    (str(path.relative_to(ROOT)), node.lineno, a.name)
                    for a in node.names
                    if a.name.startswith("_") and not (path.parent / f"{a.name}.py").exists()
                ]
    assert not found, f"private names imported from another module: {found}"


# ------------------------------------------------------------------ floors (docs/architecture.md)
def _module_name(path):
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path, modules):
    """The tpskin modules that ``path`` imports, anywhere in it (inside functions too, and the
    ``"tpskin.<module>"`` strings given to importlib)."""
    return _imports_of(path.read_text(encoding="utf-8"), path, modules)


def _imports_of(code, path, modules):
    """`_imports` of ``code``, read as the file ``path`` of the package."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            targets = [
                f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names
            ]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            targets = [node.value] if node.value in modules else []  # importlib's "tpskin.x"
        else:
            continue
        for target in targets:
            while target and target not in modules:  # tpskin.gltf.write_gltf -> tpskin.gltf
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def _import_graph():
    paths = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {name: _imports(path, paths) for name, path in paths.items()}


def _floors():
    """{module: floor} from the table of docs/architecture.md (``pkg/*``: every module of a package)."""
    modules = set(_import_graph())
    floors = {}
    for line in (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or not cells[0].isdigit():
            continue
        for entry in re.findall(r"`([\w/*]+)`", cells[2]):
            if entry.endswith("/*"):
                prefix = "tpskin." + entry[:-2].replace("/", ".") + "."
                matched = [m for m in modules if m.startswith(prefix)]
            else:
                matched = [m for m in modules if m == "tpskin." + entry.replace("/", ".")]
            assert matched, f"docs/architecture.md places {entry!r}, which is no module of tpskin/"
            floors.update(dict.fromkeys(matched, int(cells[0])))
    return floors


def _circles(graph):
    """The strongly connected groups of more than one module (Tarjan's algorithm)."""
    index, low, stack, on_stack, groups = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return groups


def test_the_import_scan_sees_lazy_relative_and_package_imports():
    graph = _import_graph()
    assert (
        "tpskin.exercise_spec" in graph["tpskin.exercises.ch01_surfaces_and_off"]
    )  # ..exercise_spec
    assert "tpskin.exercises" in graph["tpskin.checks.runner"]  # a lazy `from .. import exercises`
    fake = PACKAGE / "_scan_probe_.py"  # never written: the scan reads only what it is given
    code = "def f():\n    from .collada import x\n    importlib.import_module('tpskin.mesh')\n"
    assert {"tpskin.collada", "tpskin.mesh"} <= _imports_of(code, fake, set(graph))
    assert "tpskin.gltf" in graph["tpskin.assets"] or "tpskin.gltf._writing" in graph["tpskin.gltf"]
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_circle_and_every_import_goes_down_the_floors():
    graph = _import_graph()
    assert not _circles(graph), f"import circles: {_circles(graph)}"
    floors = _floors()
    unplaced = sorted(set(graph) - set(floors) - {"tpskin"})
    assert not unplaced, f"files with no floor in docs/architecture.md: {unplaced}"
    climbing = [
        f"{a} (floor {floors[a]}) imports {b} (floor {floors[b]})"
        for a, targets in graph.items()
        for b in targets
        if a in floors and b in floors and floors[b] > floors[a]
    ]
    assert not climbing, "imports that climb back up:\n" + "\n".join(climbing)


# ------------------------------------------------------------------ function length (issue 18)
MAX_FUNCTION_LINES = 80


def _long_functions(code, path):
    """``(name, line, length)`` of each function of ``code`` longer than the limit, its docstring
    not counted (nested functions are measured on their own and inside their parent)."""
    found = []
    for node in ast.walk(ast.parse(code)):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        length = node.end_lineno - node.lineno + 1
        first = node.body[0]
        if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
            if isinstance(first.value.value, str):
                length -= first.end_lineno - first.lineno + 1
        if length > MAX_FUNCTION_LINES:
            found.append((f"{path}:{node.lineno}", node.name, length))
    return found


def test_the_length_count_leaves_the_docstring_out():
    body = "".join(f"    x{i} = {i}\n" for i in range(MAX_FUNCTION_LINES - 1))
    doc = '    """' + "\n" * 30 + '    """\n'
    assert _long_functions(f"def f():\n{doc}{body}", "m.py") == []
    assert _long_functions(f"def f():\n{doc}{body}    y = 0\n", "m.py") == [
        ("m.py:1", "f", MAX_FUNCTION_LINES + 1)
    ]


def test_no_function_of_tpskin_is_over_80_lines():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        found += _long_functions(path.read_text(encoding="utf-8"), path.relative_to(ROOT))
    assert not found, f"functions over {MAX_FUNCTION_LINES} lines (docstring not counted): {found}"
