"""The package's layout keeps its promises: small modules, a command line without navigation or
file-format logic, no private helper used across packages, and a layout section (docs/architecture.md) that
names exactly the tree."""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "python" / "landnav"
MODULES = sorted(p for p in PKG.rglob("*.py"))


def _imports(path: Path):
    """(module, names) of every import in a file, relative ones resolved."""
    tree = ast.parse(path.read_text())
    here = ["landnav", *path.relative_to(PKG).with_suffix("").parts]
    if here[-1] == "__init__":
        here = here[:-1]
    else:
        here = here[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []
        elif isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            if node.level:
                base = here[: len(here) - (node.level - 1)]
                mod = ".".join(base + ([mod] if mod else []))
            yield mod, [a.name for a in node.names]


def test_no_module_over_400_lines():
    long = {str(p.relative_to(PKG)): n for p in MODULES if (n := len(p.read_text().splitlines())) > 400}
    assert not long, long


def test_cli_holds_no_navigation_or_file_format_logic():
    """cli/ parses options, makes a library call and prints: no numpy, pandas, scipy, pymap3d or
    the Rust core there."""
    banned = ("numpy", "pandas", "scipy", "pymap3d", "landnav._core", "pyubx2", "pynmea2", "pyarrow")
    for p in (PKG / "cli").glob("*.py"):
        for mod, names in _imports(p):
            assert not mod.startswith(banned), f"{p.name} imports {mod}"
            assert not (mod == "landnav" and "_core" in names), f"{p.name} imports landnav._core"


def test_no_private_helper_is_imported_across_packages():
    for p in MODULES:
        pkg = p.relative_to(PKG).parts[0] if len(p.relative_to(PKG).parts) > 1 else ""
        for mod, names in _imports(p):
            if not mod.startswith("landnav.") or mod == "landnav._core":
                continue
            other = mod.split(".")[1] if len(mod.split(".")) > 2 else ""
            private = [n for n in names if n.startswith("_") and n != "__version__"]
            if private and other != pkg:
                raise AssertionError(f"{p.relative_to(PKG)} imports {private} from {mod}")


def test_docs_layout_names_the_tree():
    """docs/architecture.md's layout shows every package, module and folder, and no other."""
    text = (ROOT / "docs" / "architecture.md").read_text()
    block = re.search(r"## Layout\n\n```\n(.*?)```", text, re.S).group(1)
    packages = sorted(d.name for d in PKG.iterdir() if d.is_dir() and (d / "__init__.py").exists())
    modules = sorted(p.stem for p in PKG.glob("*.py") if not p.stem.startswith("_"))
    for name in packages:
        assert f"{name}/" in block, f"docs/architecture.md layout does not show the package {name}/"
        for sub in sorted((PKG / name).glob("*.py")):
            if sub.stem != "__init__":
                assert re.search(rf"\b{sub.stem}\b", block), f"docs/architecture.md layout does not show {name}/{sub.name}"
    for name in modules:
        assert re.search(rf"\b{name}\b", block), f"docs/architecture.md layout does not show the module {name}"
    named = set(re.findall(r"(?<![\w-])([a-z_][a-z_-]*)/", block.split("python/landnav/", 1)[1].split("\nscripts/")[0]))
    folders = {d.name for d in PKG.rglob("*") if d.is_dir() and d.name != "__pycache__"}
    assert named <= folders, f"docs/architecture.md layout names folders that do not exist: {named - folders}"


def test_the_readme_is_a_front_door_and_the_docs_no_diary():
    """The README at most 400 lines; no clock time (HH:MM) and no issue number in the README
    or the docs: the git log is the diary."""
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 400
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = page.read_text()
        # a time of day, not a withholding spec (20:20:50) or an ISO stamp (T12:34:56)
        clock = [m.group(0) for m in re.finditer(r"(?<![\d:T])[0-2]\d:[0-5]\d(?![\d:])", text)]
        assert not clock, (page.name, clock[:5])
        assert not re.search(r"\bissue (#?\d+|'s)", text, re.I), page.name


def test_every_configuration_key_is_in_the_reference():
    """Every key of the schema (which summary.json's configuration_values lists whole) has its
    row in docs/configuration.md's generated reference."""
    from landnav.config.schema import SCHEMA
    text = (ROOT / "docs" / "configuration.md").read_text()
    for section, keys in SCHEMA.items():
        part = text.split(f"### [{section}]", 1)[1].split("\n### [", 1)[0]
        for key in keys:
            assert f"| `{key}` |" in part, f"{section}.{key}"
