"""Write the parameter tables of ``scenarios/README.md`` from the parameter schema.

Each table sits between ``<!-- schema:SECTION -->`` and ``<!-- /schema -->`` and is
generated from ``brakesqueal.scenario.SECTIONS[SECTION]`` (brakesqueal.schema.markdown_table);
the text around the tables is written by hand. ``tests/test_scenario_tables.py`` checks that
the committed tables are the generated ones.

Usage: ``python tools/scenario_tables.py [--check]`` (``--check``: exit 1 if the file differs).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from brakesqueal.scenario import SECTIONS
from brakesqueal.schema import markdown_table

README = Path(__file__).resolve().parents[1] / "scenarios" / "README.md"
_BLOCK = re.compile(r"(<!-- schema:(\w+) -->\n)(.*?)(<!-- /schema -->)", re.S)


def generated(text: str) -> str:
    """``text`` with every marked table replaced by the one the schema gives."""
    return _BLOCK.sub(lambda m: m.group(1) + markdown_table(SECTIONS[m.group(2)]) + m.group(4), text)


def main(argv: list[str]) -> int:
    text = README.read_text()
    new = generated(text)
    if "--check" in argv:
        return 0 if new == text else 1
    README.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
