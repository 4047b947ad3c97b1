"""Generated docs stay in step with the code."""
from pathlib import Path

from tisim.cli import case_reference

DOCS = Path(__file__).resolve().parent.parent / "docs"


def test_case_file_reference_is_current():
    assert (DOCS / "case_files.md").read_text() == case_reference(), \
        "docs/case_files.md is stale: regenerate with `tisim options > docs/case_files.md`"
