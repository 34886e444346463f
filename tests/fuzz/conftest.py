"""Fixtures of the fuzz suite: one worker process and one result log per test session."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.fuzz.session import FuzzSession


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "fuzz: hostile-input fuzz cases (issue 14), part of the default run")


@pytest.fixture(scope="session")
def fuzz() -> Iterator[FuzzSession]:
    s = FuzzSession()
    yield s
    s.close()
