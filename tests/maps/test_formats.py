"""maps.format_for: the one suffix table (the viewer's uploads read it too:
tests/viewer/test_upload_formats.py)."""

from __future__ import annotations

import doctest

import pytest
from hypothesis import given
from hypothesis import strategies as st

import maps
from maps.formats import BY_SUFFIX, YAML_SUFFIXES, suffixes_of


def test_every_suffix_names_a_format_and_every_format_has_a_suffix() -> None:
    assert set(maps.SUFFIXES) == {*BY_SUFFIX, *YAML_SUFFIXES}
    assert list(maps.SUFFIXES) == sorted(maps.SUFFIXES)
    assert {maps.format_for(f"m{s}", b"") for s in maps.SUFFIXES} == set(maps.FORMATS)
    for fmt in maps.FORMATS:
        assert all(maps.format_for(f"m{s}", b"") == fmt for s in suffixes_of(fmt))


@given(st.sampled_from(maps.SUFFIXES), st.data())
def test_the_suffix_is_case_blind(suffix: str, data: st.DataObject) -> None:
    flips = data.draw(st.lists(st.booleans(), min_size=len(suffix), max_size=len(suffix)))
    cased = "".join(c.upper() if f else c for c, f in zip(suffix, flips, strict=True))
    for content in (None, b"image: m.pgm\n", b"width: 3\n"):
        assert maps.format_for(f"dir/name{cased}", content) == maps.format_for(
            f"name{suffix}", content
        )


def test_a_yaml_is_ros_when_it_names_an_image() -> None:
    assert maps.format_for("m.yaml", b"resolution: 1\nimage: m.pgm\n") == "ros"
    assert maps.format_for("m.yml", "  image: nested, not a key of the top\n") == "description"
    assert maps.format_for("m.yaml", b"obstacles: []\n") == "description"
    assert maps.format_for("m.yaml") == "ros"  # a file to be written


@pytest.mark.parametrize(("name", "found"), [("m.exe", "'.exe'"), ("noext", "(none)")])
def test_an_unknown_suffix_names_itself_and_the_known_ones(name: str, found: str) -> None:
    with pytest.raises(maps.MapFormatError) as caught:
        maps.format_for(name)
    message = str(caught.value)
    assert found in message and ".png" in message and ".yaml" in message and ".zip" in message


def test_a_scenario_file_is_pointed_to_load_scenarios() -> None:
    with pytest.raises(maps.MapFormatError, match="load_scenarios"):
        maps.format_for("arena.map.scen")


def test_the_docstring_examples_run() -> None:
    import maps.formats

    outcome = doctest.testmod(maps.formats, verbose=False)
    assert outcome.failed == 0 and outcome.attempted > 0
