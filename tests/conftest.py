"""Shared test fixtures and helpers."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# The suite runs on a cold numba cache in CI: the first-run compile notice would add a stderr line to
# whichever subprocess compiles first. tests/test_jit.py and tests/cli/test_lazy_commands.py turn it on.
os.environ["SMQTOOL_COMPILE_NOTICE"] = "0"
# The command line compiles at numba's LLVM level 1 (smqtool.__main__); the suite's in-process runs do the
# same, so that kernels cached by a CLI subprocess and by the test process are compiled alike (numba's
# cache key does not include the level, and the levels may round differently in the last digit).
from smqtool._jit import prefer_fast_compile  # noqa: E402

prefer_fast_compile()
