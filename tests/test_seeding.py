"""Random streams with a domain tag (rdkbook.seeding): no two uses share a stream, same keys same bytes."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from rdkbook.seeding import DOMAINS, generator, seed_sequence

ROOT = Path(__file__).resolve().parent.parent


def draws(domain, *keys, n=8):
    return generator(domain, *keys).random(n)


def test_the_same_domain_and_keys_give_the_same_bytes():
    assert np.array_equal(draws("trial", 0, "steady", "slow", "carpet", 3), draws("trial", 0, "steady", "slow", "carpet", 3))


def test_domains_never_share_a_stream():
    assert not np.array_equal(draws("trial", 0, 1), draws("execution", 0, 1))


def test_trailing_zero_keys_are_keys_not_padding():
    # numpy pads entropy with zeros: SeedSequence([0, 1]) is SeedSequence([0, 1, 0, 0])
    assert np.array_equal(np.random.default_rng([0, 1]).random(4), np.random.default_rng([0, 1, 0, 0]).random(4))
    assert not np.array_equal(draws("trial", 0, 1), draws("trial", 0, 1, 0, 0))


def test_keys_keep_their_type_and_order():
    assert not np.array_equal(draws("trial", 1, 2), draws("trial", 2, 1))
    assert not np.array_equal(draws("trial", "1"), draws("trial", 1))
    assert not np.array_equal(draws("trial", 0.1), draws("trial", 0.1 + 1e-15))


def test_unknown_domains_and_keys_are_refused():
    with pytest.raises(ValueError, match="unknown random domain 'trials'"):
        seed_sequence("trials", 0)
    with pytest.raises(TypeError, match="list"):
        seed_sequence("trial", [0, 1])
    with pytest.raises(ValueError, match="finite"):
        seed_sequence("trial", float("nan"))


def test_every_draw_in_the_package_names_a_known_domain_and_none_uses_a_bare_seed():
    """No ``default_rng(seed)`` or ``SeedSequence([...])`` of its own in the package: every stream comes
    from rdkbook.seeding with a domain of DOMAINS written as a literal."""
    used = set()
    for path in sorted((ROOT / "rdkbook").rglob("*.py")):
        if path.name == "seeding.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call):
                name = getattr(node.func, "attr", getattr(node.func, "id", ""))
                if name in ("default_rng", "SeedSequence"):
                    pytest.fail(f"{path.relative_to(ROOT)}:{node.lineno} draws from a stream of its own ({name})")
                if name in ("generator", "seed_sequence", "spawn") and node.args:
                    first = node.args[0]
                    assert isinstance(first, ast.Constant) and first.value in DOMAINS, (
                        f"{path.relative_to(ROOT)}:{node.lineno}: the domain must be a literal of DOMAINS")
                    used.add(first.value)
    assert used >= {"trial", "execution", "gait measurement", "generated map", "fingerprint"}
