"""The README and the documentation site stay consistent with each other and with CI (no build,
no MkDocs needed: plain file checks; ``mkdocs build --strict`` in ``.ci/run`` checks the rest).

* ``.ci/run`` runs exactly the README's install-and-test command, as its first command.
* The README's two commands are there, and the main job's run directory is no sweep's or
  study's ``--out`` anywhere in the README or the docs.
* Every relative link of the README points to a file or folder of the repository.
* Every Markdown page under ``docs/`` is in the ``mkdocs.yml`` nav, and every nav entry exists.
* The README's status table is the one on the site's home page (links aside).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
DOCS = ROOT / "docs"

INSTALL_AND_TEST = ('python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[test]" '
                    "&& python -m pytest -q -n auto")
MAIN_JOB = ('python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[fft]" '
            "&& ibfsi run cases/ring_resonance_2d.toml --out runs/ring_resonance_2d")


def _code_blocks(text: str) -> list[str]:
    return re.findall(r"```bash\n(.*?)```", text, flags=re.S)


def test_ci_runs_the_readmes_install_and_test_command_first():
    assert INSTALL_AND_TEST in _code_blocks(README)[1]
    assert MAIN_JOB in _code_blocks(README)[0]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    commands = [ln for ln in ci.splitlines()
                if ln.strip() and not ln.startswith("#") and not ln.startswith(("set ", "cd "))]
    assert commands[0] == INSTALL_AND_TEST
    assert "mkdocs build --strict" in ci and "mkdocs build --strict" in README


def test_no_sweep_or_study_writes_into_the_main_jobs_run_directory():
    texts = [README] + [p.read_text(encoding="utf-8") for p in DOCS.rglob("*.md")]
    outs = set()
    for text in texts:
        for cmd in re.findall(r"ibfsi (?:sweep|converge)\s[^\n]*", text):
            m = re.search(r"--out\s+(\S+)", cmd)
            if m:
                outs.add(m.group(1).rstrip("/"))
    assert "runs/ring_resonance_2d" not in outs


def test_readme_links_point_into_the_repository():
    links = re.findall(r"\]\(([^)\s]+)\)", README)
    local = [u for u in links if not re.match(r"[a-z]+://", u)]
    assert local, "the README links to the docs"
    for url in local:
        path = url.split("#", 1)[0]
        assert not path.startswith("/"), f"absolute link in README: {url}"
        assert (ROOT / path).exists(), f"README links to a missing path: {url}"


def _nav_pages() -> list[str]:
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    nav = text.split("\nnav:", 1)[1]
    return re.findall(r":\s*([\w./-]+\.md)\s*$", nav, flags=re.M)


def test_every_docs_page_is_in_the_nav():
    nav = _nav_pages()
    assert len(nav) == len(set(nav)), "a page is twice in the nav"
    for page in nav:
        assert (DOCS / page).is_file(), f"mkdocs.yml nav names a missing page: {page}"
    pages = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")
             if not p.relative_to(DOCS).as_posix().startswith("_")}
    missing = sorted(pages - set(nav))
    assert not missing, f"pages missing from the mkdocs.yml nav: {missing}"


def _status_rows(text: str) -> list[str]:
    table = text.split("## Status\n", 1)[1]
    rows = [ln for ln in table.splitlines() if ln.startswith("|")]
    return [re.sub(r"\]\([^)]*\)", "]()", r) for r in rows]


def test_the_status_table_is_the_same_in_readme_and_on_the_site():
    home = (DOCS / "index.md").read_text(encoding="utf-8")
    assert _status_rows(README) == _status_rows(home)


def test_the_guides_structure_example_is_a_valid_case():
    """The case-file guide's rod-on-a-free-core example (its last TOML block) validates as a case
    once a grid, fluid and time are put in front of it: a user copying it gets no key error."""
    from ibfsi.io.case import loads_case

    text = (DOCS / "guide" / "case_files.md").read_text(encoding="utf-8")
    block = re.findall(r"```toml\n(.*?)```", text, flags=re.S)[-1]
    head = ('[case]\nname = "guide"\n[grid]\ncells = [80, 48, 64]\nlength = [0.2, 0.12, 0.16]\n'
            "[fluid]\ndensity = 1000.0\nviscosity = 1e-3\n[time]\nt_end = 0.01\ndt = 2.5e-3\n")
    case = loads_case(head + block)
    assert case.data["structure"]["core_freedom"] == "free"
