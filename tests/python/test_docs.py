"""docs/architecture.md is true to the code where a claim is checkable: every file it cites
exists, and every name it cites (a class, a function, a C++ symbol, a constant) is one the code
defines. A file moved or a function renamed without the page following fails here."""

from __future__ import annotations

import re

from conftest import ROOT

PAGE = ROOT / "docs" / "architecture.md"
#: The code a cited name is looked for in.
CODE_DIRS = ("addon", "native", "tools", "tests", "bench", "scripts")
CODE_SUFFIXES = (".py", ".cpp", ".hpp", ".pyi", ".txt")
#: Cited words that name no file or symbol (math, values, spellings).
NOT_NAMES = {"auto", "canonical", "stacked", "median", "mean", "ctw", "gram", "keyframes", "band"}


def cited() -> list[str]:
    return sorted(set(re.findall(r"`([^`\n]+)`", PAGE.read_text(encoding="utf-8"))))


def code_text() -> str:
    parts = []
    for folder in CODE_DIRS:
        for path in (ROOT / folder).rglob("*"):
            if path.suffix in CODE_SUFFIXES and "__pycache__" not in path.parts:
                parts.append(path.read_text(encoding="utf-8", errors="replace"))
    return "\n".join(parts)


def is_file(token: str) -> bool:
    return bool(re.fullmatch(r"[\w./-]+\.(py|cpp|hpp|pyi|md)", token))


def test_every_file_the_architecture_page_cites_exists():
    missing = []
    for token in cited():
        if not is_file(token):
            continue
        if not any(ROOT.glob(f"**/{token}")):
            missing.append(token)
    assert not missing, f"docs/architecture.md cites files that do not exist: {missing}"


def names_cited() -> list[str]:
    """The symbols cited: `a.b.c`, `ns::name`, `name()`, `CamelCase`, `UPPER_CASE`; the last
    name of each."""
    out = []
    for token in cited():
        if is_file(token) or " " in token:
            continue
        token = token.removesuffix("()")
        if not re.fullmatch(r"[A-Za-z_][\w]*((\.|::)[A-Za-z_]\w*)*", token):
            continue
        last = re.split(r"\.|::", token)[-1]
        if last in NOT_NAMES or len(last) < 3:
            continue
        out.append(last)
    return sorted(set(out))


def test_every_name_the_architecture_page_cites_is_in_the_code():
    code = code_text()
    missing = [n for n in names_cited() if not re.search(rf"\b{re.escape(n)}\b", code)]
    assert not missing, f"docs/architecture.md cites names the code does not have: {missing}"
