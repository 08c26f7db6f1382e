"""The documentation stands alone and stays true: README.md short, every relative link in
README.md and docs/*.md pointing at a file (and heading) that exists, no file citing a path
outside the repository, every test module and markdown page the code names present, the
README's Python example running, the example record reading."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = sorted((ROOT / "docs").glob("*.md"))
PAGES = [ROOT / "README.md"] + DOCS
SOURCES = ("yaw_drake", "tests", "scripts", "docs")
# written in two parts, so that this file does not name them itself
OUTSIDE = ("../" + "shared", "/work/" + "shared")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def text_files():
    for top in SOURCES:
        for p in sorted((ROOT / top).rglob("*")):
            if p.is_file() and "__pycache__" not in p.parts and p.suffix in (
                    ".py", ".md", ".yaml", ".yml", ".json", ".txt", ".csv", ".sdf", ".xml"):
                yield p
    yield ROOT / "README.md"


def slug(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def anchors(page: Path) -> set:
    out, fenced = set(), False
    for line in page.read_text().splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and line.startswith("#"):
            out.add(slug(line.lstrip("#")))
    return out


def links(page: Path):
    fenced = False
    for line in page.read_text().splitlines():
        if line.startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            yield from LINK.findall(line)


def test_the_docs_exist():
    for need in ("docs/validation.md", "docs/chapter5.md", "docs/diagnosis.md", "docs/doe.md",
                 "docs/simplified-plant.md", "docs/performance.md", "docs/measured-data.md",
                 "docs/interfaces.md", "docs/thesis-notes.md"):
        assert (ROOT / need).is_file(), f"{need} missing"


def test_readme_is_at_most_300_lines():
    n = len((ROOT / "README.md").read_text().splitlines())
    assert n <= 300, f"README.md has {n} lines"


def test_readme_shows_the_two_commands():
    text = (ROOT / "README.md").read_text()
    assert "make run" in text and "make test" in text


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page):
    bad = []
    for target in links(page):
        if re.match(r"^[a-z]+:", target):          # http:, https:, mailto:
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            bad.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            bad.append(f"{target}: no heading '{anchor}' in {dest.name}")
    assert not bad, f"{page.relative_to(ROOT)}: " + "; ".join(bad)


def test_nothing_cites_a_path_outside_the_repository():
    bad = [f"{p.relative_to(ROOT)}:{i}" for p in text_files()
           for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
           if any(o in line for o in OUTSIDE)]
    assert not bad, "cites a path outside the repository: " + ", ".join(bad)


# markdown files the commands write into their --out folders (not pages of the repository)
WRITTEN_PAGES = {"report.md", "summary.md", "compare.md", "fleet_report.md"}


def test_every_cited_test_file_and_markdown_page_exists():
    """A docstring or page that names a test module under tests/ or a markdown page names a
    file that is there: a test that moved, or a page outside the repository, fails here."""
    cited = re.compile(r"(?<![\w/.-])"
                       r"((?:tests|docs)/[\w/-]+(?:\.[\w-]+)*\.(?:py|md)|[\w-]+\.md)\b")
    bad = []
    for p in text_files():
        for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1):
            for name in cited.findall(line):
                here = [ROOT / name, p.parent / name]       # a docs/ path, from anywhere
                if name not in WRITTEN_PAGES and not any(c.is_file() for c in here):
                    bad.append(f"{p.relative_to(ROOT)}:{i} {name}")
    assert not bad, "names a file that does not exist: " + ", ".join(bad)


def test_the_readme_python_example_runs():
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has no python example"
    namespace = {}
    exec(compile(blocks[0], "README.md (python example)", "exec"), namespace)
    res = namespace["res"]
    assert res.steps > 100 and res.derivative_evals >= res.steps
    assert 6.0 < float(res["rudder_deg"].max()) < 9.0      # the 1/3 release reaches ~7.5 deg


def test_the_example_record_reads():
    from yaw_drake.model import measured
    rec = measured.read(ROOT / "docs" / "examples" / "pedal_release.csv", warn=False)
    assert rec.metadata["maneuver"] == "pedal_release"
    assert {"pedal_force_N", "rudder_deg"} <= set(rec.channels)
    assert len(rec.t) > 50 and rec.t[0] == 0.0
