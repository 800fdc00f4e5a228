"""rdkbook.io's readers: a table's header line without splitting the whole table."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rdkbook.io import header_line

#: Every line break str.splitlines knows, and other text.
PIECES = st.lists(st.sampled_from(["a", "b,c", " ", "\t", "\n", "\r", "\r\n", "\x0b", "\x0c", "\x1c", "\x85", "\u2028",
                                   "é", ";"]), min_size=0, max_size=30)


@settings(max_examples=300, deadline=None)
@given(PIECES)
def test_the_header_line_is_the_first_line_after_leading_whitespace(pieces):
    text = "".join(pieces)
    if not text.strip():
        with pytest.raises(IndexError):
            header_line(text)
        return
    assert header_line(text) == text.lstrip().splitlines()[0]


def test_the_header_line_of_the_shipped_success_table():
    from rdkbook.risk.success import DEFAULT_SUCCESS_PATH

    text = DEFAULT_SUCCESS_PATH.read_text()
    assert header_line(text) == text.splitlines()[0] and header_line(text).startswith("controller,")
