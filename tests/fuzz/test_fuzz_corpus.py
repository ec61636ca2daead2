"""Replays the coverage-guided fuzzer's kept corpus (tests/fuzz/corpus/protocols, grown by
`protocols_target.py` under atheris) through the same target, without atheris: every input
that once found new code must still run without a finding."""

from __future__ import annotations

import os

import protocols_target as target
import pytest

CORPUS = os.path.join(os.path.dirname(__file__), "corpus", "protocols")
FILES = sorted(os.listdir(CORPUS)) if os.path.isdir(CORPUS) else []


def test_the_corpus_is_kept():
    assert len(FILES) >= 200, "the fuzz corpus is missing: re-run protocols_target.py"


def test_every_corpus_input_replays_without_a_finding():
    for name in FILES:
        with open(os.path.join(CORPUS, name), "rb") as fh:
            target.one_input(fh.read())


@pytest.mark.parametrize("data", [b"", b"\x00" * 64, b"\xfd" * 300, bytes(range(256))])
def test_degenerate_inputs_are_no_finding(data):
    target.one_input(data)
