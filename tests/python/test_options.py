"""One vocabulary: the command line's flags and choices are the options table's, whose enum values
are the compiled core's bound enums; docs/python.md prints the table as it is; every value the
table offers is one the core accepts."""

from __future__ import annotations

import argparse
import pathlib

import pytest

import motion_align as ma
from motion_align import _native
from motion_align.cli import build_parser
from motion_align.core.options import BY_NAME, DEFAULTS, OPTIONS, enum_names, option_table

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "python.md"
BEGIN, END = "<!-- options: begin -->", "<!-- options: end -->"


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


@pytest.mark.parametrize("enum, bound", [
    ("method", "Method"), ("match", "Match"), ("combine", "Combine"), ("ends", "Ends"),
    ("feature_frame", "FeatureFrame"), ("mirror", "Mirror"), ("keyframe_events", "KeyframeEvents"),
    ("coarse_to_fine", "CoarseToFine"),
])  # fmt: skip
def test_the_table_spells_each_bound_enum_value_once(enum, bound):
    names = enum_names(enum)
    members = getattr(_native, bound).__members__
    assert len(names) == len(members) == len(set(names))
    parse = getattr(_native, f"parse_{enum}")
    for name, value in zip(names, members.values(), strict=True):
        assert name == name.lower() and parse(name) == value


@pytest.mark.parametrize("command", ["align", "check", "batch", "distances", "search"])
def test_the_command_line_offers_the_bound_enums(command):
    p = _subparsers(build_parser())[command]
    flags = {a.option_strings[0]: a for a in p._actions if a.option_strings}
    for opt in OPTIONS:
        if "cli" not in opt.surfaces:
            assert opt.flag not in flags, opt.name
            continue
        assert opt.flag in flags, (command, opt.name)
        if opt.choices:
            assert tuple(flags[opt.flag].choices) == opt.choices, opt.name
        assert flags[opt.flag].help.startswith(opt.help)


def test_every_value_the_table_offers_is_accepted():
    ref = ma.load_bvh(ROOT / "tests" / "data" / "karate_right_arm_1.bvh")
    for opt in OPTIONS:
        for value in opt.choices:
            if opt.name == "method":
                ma.core.options.native_options(value, None)
            elif opt.name != "performers":
                ma.core.options.native_options("srvt_r3", None, **{opt.name: value})
    assert DEFAULTS["ends"] == "pinned" and DEFAULTS["frame"] == "auto"
    assert BY_NAME["frame"].choices == enum_names("feature_frame")
    with pytest.raises(ValueError, match="frame"):
        ma.align(ref, ref, frame="sideways")
    with pytest.raises(ValueError, match="wobble"):
        ma.align(ref, ref, wobble=1)


def test_the_option_docs_are_the_options_table():
    text = DOC.read_text(encoding="utf-8")
    assert BEGIN in text and END in text, "docs/python.md lost its options table markers"
    shown = text.split(BEGIN, 1)[1].split(END, 1)[0].strip()
    assert shown == option_table(), (
        "docs/python.md's options table differs from the options table: paste "
        "motion_align.core.options.option_table() between its markers"
    )
