"""A result folder's names live in tcsim/study/folder.py alone, and ResultFolder holds them.

The test reads tcsim's source (no import): a string constant that is a result folder's file
or folder name (or a path starting with one), anywhere but in folder.py and outside
docstrings, is a second place that spells the layout."""

import ast
from pathlib import Path

from tcsim.study import folder as result_folder
from tcsim.study.folder import ResultFolder

PACKAGE = Path(__file__).resolve().parents[1] / "tcsim"
NAMES = (result_folder.BEST, result_folder.RUN, result_folder.JOURNAL,
         result_folder.CASES_JOURNAL, result_folder.RESOLVED, result_folder.RUNS_FOLDER,
         result_folder.MODELS, result_folder.FIGURES, result_folder.BAND, result_folder.PAGE,
         result_folder.NOISE_JSON, result_folder.NOISE_CSV,  # (noise/: also a key's name)
         result_folder.SAME_LENGTH, result_folder.SIMULATION,  # (f"simulate_{curve}")
         *result_folder.MULTI_FILES)


def _docstrings(tree) -> set:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def spelled(path: Path) -> list:
    """(line, text) of every string constant in the file that names a result folder's part."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    skip = _docstrings(tree)
    found = []
    for node in ast.walk(tree):
        if (isinstance(node, ast.Constant) and isinstance(node.value, str)
                and id(node) not in skip):
            text = node.value.strip("/")
            if any(text == n or text.startswith(n + "/") or text.endswith("/" + n)
                   for n in NAMES):
                found.append((node.lineno, node.value))
    return found


def test_no_module_but_folder_py_spells_a_result_folder_path():
    others = {str(p.relative_to(PACKAGE.parent)): spelled(p) for p in sorted(PACKAGE.rglob("*.py"))
              if p != PACKAGE / "study" / "folder.py"}
    assert {f: hits for f, hits in others.items() if hits} == {}


def test_the_check_finds_a_spelled_name(tmp_path):
    source = tmp_path / "m.py"
    source.write_text('"""best.json in a docstring is fine."""\nPATH = "runs/initial"\n'
                      'X = folder / "best.json"\n')
    assert [line for line, _ in spelled(source)] == [2, 3]


def test_result_folder_paths():
    folder = ResultFolder("out")
    assert folder.best == Path("out") / "best.json"
    assert folder.run("best", "v80") == Path("out") / "runs" / "best" / "v80"
    assert folder.band_runs == Path("out") / "runs" / "band"
    assert folder.route("r1").journal == Path("out") / "r1" / "evaluations.jsonl"
