"""The repository's copy of the contracts is the shared one, word for word."""

from __future__ import annotations

import pytest

from tests.conftest import ROOT, SHARED_CONTRACTS

DOCS = ROOT / "docs" / "contracts"


def test_the_repository_holds_every_contract() -> None:
    names = {p.name for p in DOCS.iterdir()}
    assert {"cli.md", "scanner.md", "scene-format.md", "scene-model.md",
            "scene-model.schema.json", "trial-log.md"} <= names


@pytest.mark.parametrize("name", sorted(p.name for p in DOCS.iterdir()))
def test_contract_in_step_with_shared(name: str) -> None:
    shared = SHARED_CONTRACTS / name
    if not SHARED_CONTRACTS.is_dir():
        pytest.skip(f"{SHARED_CONTRACTS} is not there: nothing to compare with")
    assert shared.exists(), f"docs/contracts/{name} is not a shared contract"
    assert (DOCS / name).read_bytes() == shared.read_bytes(), (
        f"docs/contracts/{name} differs from {shared}: copy the shared one")
