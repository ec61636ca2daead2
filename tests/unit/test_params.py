"""ParamStore / ParamSpec / pid_specs: declaration rules, validated set, stable index,
listeners with rollback, parameter-file loading and atomic saving."""

from __future__ import annotations

import math
import os

import pytest

from autopilot.params import MAX_NAME_LEN, ParamError, ParamSpec, ParamStore, pid_specs


def _store() -> ParamStore:
    return ParamStore(
        [
            ParamSpec("ALPHA", 1.0, 0.0, 10.0, "m"),
            ParamSpec("BETA", 5.0, -5.0, 5.0),
            ParamSpec("COUNT", 3, 0, 10, integer=True),
            ParamSpec("GAMMA_X", 0.5, 0.0, 1.0),
        ]
    )


# -- declaration ---------------------------------------------------------------------------
def test_name_of_17_characters_is_refused_at_declaration_and_16_is_accepted():
    assert MAX_NAME_LEN == 16
    ok = ParamSpec("A" * 16, 0.0, 0.0, 1.0)
    assert ok.name == "A" * 16
    with pytest.raises(ParamError, match="1..16"):
        ParamSpec("A" * 17, 0.0, 0.0, 1.0)
    with pytest.raises(ParamError):
        ParamSpec("", 0.0, 0.0, 1.0)


def test_default_outside_range_is_refused_at_declaration():
    with pytest.raises(ParamError, match="outside"):
        ParamSpec("X", 2.0, 0.0, 1.0)


def test_duplicate_name_is_refused_by_the_store():
    with pytest.raises(ParamError, match="twice"):
        ParamStore([ParamSpec("X", 0.0, 0.0, 1.0), ParamSpec("X", 0.5, 0.0, 1.0)])


def test_pid_specs_declares_the_ac_pid_block_in_order_with_defaults():
    specs = pid_specs("ATC_RAT_RLL_", 1.5, 0.5, 0.03, 0.4, ff=0.1, fltt=20.0, flte=2.5, fltd=10.0)
    assert [s.name for s in specs] == [
        "ATC_RAT_RLL_" + k for k in ("P", "I", "D", "FF", "IMAX", "FLTT", "FLTE", "FLTD")
    ]
    assert [s.default for s in specs] == [1.5, 0.5, 0.03, 0.1, 0.4, 20.0, 2.5, 10.0]
    assert max(len(s.name) for s in specs) == 16
    # a prefix that makes "...IMAX" 17 characters is refused
    with pytest.raises(ParamError):
        pid_specs("ATC_RATE_RLL_", 1.0, 0.0, 0.0, 0.0)


# -- set -----------------------------------------------------------------------------------
def test_set_stores_an_in_range_value_and_returns_it():
    s = _store()
    assert s.set("ALPHA", 7.25) == 7.25
    assert s["ALPHA"] == 7.25


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, 10.0001, -0.5, "abc", None])
def test_set_refuses_bad_value_and_keeps_the_old_one(value):
    s = _store()
    s.set("ALPHA", 2.0)
    with pytest.raises(ParamError, match="ALPHA"):
        s.set("ALPHA", value)
    assert s["ALPHA"] == 2.0


def test_set_refuses_unknown_name():
    s = _store()
    with pytest.raises(ParamError, match="unknown parameter 'NOPE'"):
        s.set("NOPE", 1.0)
    assert "NOPE" not in s


def test_range_ends_are_inclusive():
    s = _store()
    assert s.set("BETA", -5.0) == -5.0
    assert s.set("BETA", 5.0) == 5.0


def test_integer_parameter_rounds_to_nearest_whole_number():
    s = _store()
    assert s.set("COUNT", 2.6) == 3.0
    assert s["COUNT"] == 3.0
    assert s.set("COUNT", 7.4) == 7.0
    # rounding happens before the range check: 10.4 rounds to the maximum 10
    assert s.set("COUNT", 10.4) == 10.0
    with pytest.raises(ParamError):
        s.set("COUNT", 10.6)
    assert s["COUNT"] == 10.0


# -- index ---------------------------------------------------------------------------------
def test_index_is_declaration_order_and_name_at_inverts_it():
    s = _store()
    assert s.names() == ["ALPHA", "BETA", "COUNT", "GAMMA_X"]
    assert [s.index(n) for n in s.names()] == [0, 1, 2, 3]
    assert [s.name_at(i) for i in range(len(s))] == s.names()
    s.set("GAMMA_X", 0.9)  # setting values does not reorder
    assert s.index("GAMMA_X") == 3


def test_index_of_unknown_name_and_name_at_out_of_range_raise():
    s = _store()
    with pytest.raises(ParamError):
        s.index("NOPE")
    with pytest.raises(ParamError, match="0..3"):
        s.name_at(4)
    with pytest.raises(ParamError):
        s.name_at(-1)


def test_group_strips_the_prefix():
    s = ParamStore(pid_specs("RAT_", 1.0, 2.0, 3.0, 4.0))
    g = s.group("RAT_")
    assert g["P"] == 1.0 and g["I"] == 2.0 and g["D"] == 3.0 and g["IMAX"] == 4.0
    assert len(g) == 8


def test_group_keeps_declaration_order_and_matches_only_the_prefix():
    # declared out of alphabetical order, with names that sort between and around the group
    specs = [*pid_specs("RAT_", 1.0, 2.0, 3.0, 4.0), ParamSpec("RAT", 5.0, 0, 10), ParamSpec("RATE_MAX", 6.0, 0, 10)]
    specs += [ParamSpec("A_FIRST", 7.0, 0, 10), ParamSpec("RAT_Z", 8.0, 0, 10)]
    s = ParamStore(specs)
    names = s.names()
    for prefix in ("RAT_", "RAT", "R", "A_", "", "RAT_I", "ZZ", "RAT_ZZ"):
        want = {n[len(prefix) :]: s[n] for n in names if n.startswith(prefix)}
        assert list(s.group(prefix).items()) == list(want.items()), prefix
    assert list(s.group("RAT_"))[:2] == ["P", "I"] and list(s.group("RAT_"))[-1] == "Z"


# -- listeners -----------------------------------------------------------------------------
def test_listener_fires_on_accepted_change_only_and_matches_prefix():
    s = _store()
    calls = []
    s.subscribe("GAMMA", lambda n, v: calls.append((n, v)))
    s.set("GAMMA_X", 0.75)
    s.set("GAMMA_X", 0.75)  # unchanged: no call
    with pytest.raises(ParamError):
        s.set("GAMMA_X", 2.0)  # refused: no call
    s.set("ALPHA", 3.0)  # other prefix: no call
    assert calls == [("GAMMA_X", 0.75)]


def test_listener_raising_param_error_rolls_the_value_back():
    s = _store()
    seen = []
    s.subscribe("", lambda n, v: seen.append(v))

    def veto(name, value):
        if value > 5.0:
            raise ParamError("too big for the controller")

    s.subscribe("ALPHA", veto)
    with pytest.raises(ParamError, match="too big"):
        s.set("ALPHA", 8.0)
    assert s["ALPHA"] == 1.0
    # the first listener saw the new value and then the restored old one
    assert seen == [8.0, 1.0]


def test_set_with_save_path_writes_the_file(tmp_path):
    s = _store()
    path = tmp_path / "p.parm"
    s.save_path = str(path)
    s.set("ALPHA", 4.5)
    assert "ALPHA 4.5\n" in path.read_text()
    s.set("BETA", 1.0, save=False)
    assert "BETA 5\n" in path.read_text()


# -- load_file -----------------------------------------------------------------------------
def test_load_file_parses_space_and_comma_forms_with_comments(tmp_path):
    f = tmp_path / "in.parm"
    f.write_text("# header comment\nALPHA 2.5\n\nBETA,-1.25   # trailing comment\n   COUNT\t4\n")
    s = _store()
    assert s.load_file(str(f)) == 3
    assert (s["ALPHA"], s["BETA"], s["COUNT"]) == (2.5, -1.25, 4.0)


@pytest.mark.parametrize(
    "bad_line, lineno",
    [
        ("ALPHA 1 2", 3),
        ("ALPHA", 3),
        ("ALPHA abc", 3),
        ("NOPE 1", 3),
        ("ALPHA 99", 3),
    ],
)
def test_load_file_reports_bad_line_with_its_number(tmp_path, bad_line, lineno):
    f = tmp_path / "bad.parm"
    f.write_text("# c\nBETA 1\n" + bad_line + "\nGAMMA_X 0.1\n")
    s = _store()
    with pytest.raises(ParamError) as ei:
        s.load_file(str(f))
    assert f"{f}:{lineno}:" in str(ei.value)
    assert s["GAMMA_X"] == 0.5  # nothing after the bad line was applied


# -- save ----------------------------------------------------------------------------------
def test_save_replaces_the_file_whole_and_leaves_no_temp_file(tmp_path):
    path = tmp_path / "params.parm"
    path.write_text("OLD CONTENT THAT IS MUCH LONGER THAN THE NEW ONE " * 50)
    s = _store()
    s.set("ALPHA", 0.125)
    s.save(str(path))
    assert path.read_text() == "ALPHA 0.125\nBETA 5\nCOUNT 3\nGAMMA_X 0.5\n"
    assert sorted(os.listdir(tmp_path)) == ["params.parm"]
    # round trip
    s2 = _store()
    assert s2.load_file(str(path)) == 4
    assert s2["ALPHA"] == 0.125


def _rename_fails(src, dst):
    assert os.path.exists(src)  # the temp file was fully written before the rename
    raise OSError(28, "No space left on device")


def _fsync_fails(fd):
    raise OSError(5, "Input/output error")


@pytest.mark.parametrize(
    "os_call,fake,match",
    [("replace", _rename_fails, "No space"), ("fsync", _fsync_fails, "Input/output")],
    ids=["at-rename", "during-write"],
)
def test_save_failing_keeps_old_file_and_removes_temp(tmp_path, monkeypatch, os_call, fake, match):
    path = tmp_path / "params.parm"
    path.write_text("ALPHA 9\n")
    s = _store()
    monkeypatch.setattr(os, os_call, fake)
    with pytest.raises(OSError, match=match):
        s.save(str(path))
    assert path.read_text() == "ALPHA 9\n"
    assert sorted(os.listdir(tmp_path)) == ["params.parm"]


def test_save_keeps_the_permission_bits_of_the_file_it_replaces(tmp_path):
    import stat

    path = tmp_path / "params.parm"
    path.write_text("ALPHA 9\n")
    os.chmod(path, 0o644)
    _store().save(str(path))
    assert path.read_text().startswith("ALPHA 1\n")
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o644
