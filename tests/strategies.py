"""Hypothesis strategies the property tests share."""
from hypothesis import strategies as st


@st.composite
def maps(draw, max_side=7):
    """A random map text with at least one free cell."""
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    cells = draw(st.lists(st.sampled_from("-rcd"), min_size=h * w, max_size=h * w))
    if all(c == "-" for c in cells):
        cells[draw(st.integers(0, h * w - 1))] = draw(st.sampled_from("rcd"))
    return "\n".join("".join(cells[y * w:(y + 1) * w]) for y in range(h))
