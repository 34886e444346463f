"""docs/tutorial.md runs as written: its python blocks, in order, as one script."""

from __future__ import annotations

import re
from pathlib import Path

TUTORIAL = Path(__file__).resolve().parents[2] / "docs" / "tutorial.md"


def test_tutorial_runs(capsys) -> None:  # type: ignore[no-untyped-def]
    blocks = re.findall(r"```python\n(.*?)```", TUTORIAL.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 7
    exec(compile("\n".join(blocks), str(TUTORIAL), "exec"), {"__name__": "tutorial"})
    out = capsys.readouterr().out
    assert "max payload" in out and "refused:" in out and "certified" in out


def test_readme_python_block_runs() -> None:
    readme = TUTORIAL.parents[1] / "README.md"
    blocks = re.findall(r"```python\n(.*?)```", readme.read_text(encoding="utf-8"), re.S)
    assert blocks, "the README lost its Python example"
    env: dict[str, object] = {"__name__": "readme"}
    exec(compile("\n".join(blocks), str(readme), "exec"), env)
    assert env["cert"].certified  # type: ignore[attr-defined]
