"""QGC WPL 110 parser/writer and number formatting."""

import pytest

from gcs_tools.errors import WaypointFileError
from gcs_tools.fmt import format_param_value, shortest_float32, to_float32
from gcs_tools.waypoints import (
    HEADER,
    MissionItem,
    format_wpl,
    load_wpl,
    parse_wpl,
    save_wpl,
    takeoff_altitude,
)

SQUARE = (
    "QGC WPL 110\n"
    "0\t1\t0\t16\t0\t0\t0\t0\t-35.363262\t149.165237\t584.09\t1\n"
    "1\t0\t3\t22\t0.00000000\t0.00000000\t0.00000000\t0.00000000\t0.00000000\t0.00000000\t15.000000\t1\n"
    "2\t0\t3\t16\t0\t0\t0\t0\t-35.3632620\t149.1654370\t15\t1\n"
    "3\t0\t3\t16\t2.5\t0\t0\t0\t-35.3614620\t149.1654370\t20.5\t1\n"
    "4\t0\t3\t21\t0\t0\t0\t0\t0\t0\t0\t1\n"
)


def test_parse_fields_and_types():
    items = parse_wpl(SQUARE)
    assert len(items) == 5
    home, takeoff, wp1, wp2, land = items
    assert home == MissionItem(0, 16, 0, 0.0, 0.0, 0.0, 0.0, -35.363262, 149.165237, 584.09, 1, 1)
    assert (takeoff.command, takeoff.frame, takeoff.alt_m) == (22, 3, 15.0)
    assert (wp2.param1, wp2.lat, wp2.lon, wp2.alt) == (2.5, -35.361462, 149.165437, 20.5)
    assert land.command == 21
    assert all(isinstance(i.seq, int) and isinstance(i.lat_deg, float) for i in items)
    with pytest.raises(AttributeError):
        home.alt_m = 3.0  # frozen


def test_round_trip_through_file_is_exact(tmp_path):
    items = parse_wpl(SQUARE)
    path = tmp_path / "square.waypoints"
    save_wpl(path, items)
    text = path.read_text()
    assert text.splitlines()[0] == HEADER
    assert all(len(line.split("\t")) == 12 for line in text.splitlines()[1:])
    assert load_wpl(path) == items
    # Writing again gives the identical text.
    assert format_wpl(load_wpl(path)) == text


def test_round_trip_keeps_awkward_floats():
    items = [
        MissionItem(0, 16, 0, lat_deg=0.1 + 0.2, lon_deg=-179.99999999, alt_m=1e-9),
        MissionItem(1, 16, 3, param1=123456.789012345, lat_deg=47.3977419, lon_deg=8.5455938, alt_m=12.3),
    ]
    assert parse_wpl(format_wpl(items)) == items


def test_accepts_spaces_blank_lines_and_bom():
    text = "\ufeffQGC WPL 110\n\n0 1 0 16 0 0 0 0 1 2 3 1\n   \n1 0 3 16 0 0 0 0 1 2 3 1\n"
    items = parse_wpl(text)
    assert [i.seq for i in items] == [0, 1]


def test_header_only_is_empty_mission():
    assert parse_wpl("QGC WPL 110\n") == []


@pytest.mark.parametrize(
    "text, lineno, fragment",
    [
        ("QGC WPL 100\n", 1, "expected header"),
        ("", 1, "expected header"),
        ("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t1\t2\t3\n", 2, "expected 12 fields, got 11"),
        ("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t1\t2\t3\t1\t9\n", 2, "expected 12 fields, got 13"),
        ("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\tabc\t2\t3\t1\n", 2, "field x must be a number"),
        ("QGC WPL 110\n0\t1\tx\t16\t0\t0\t0\t0\t1\t2\t3\t1\n", 2, "field frame must be an integer"),
        ("QGC WPL 110\n0\t1\t0\t16.5\t0\t0\t0\t0\t1\t2\t3\t1\n", 2, "field command must be an integer"),
        ("QGC WPL 110\n0\t2\t0\t16\t0\t0\t0\t0\t1\t2\t3\t1\n", 2, "field current must be in 0..1"),
        ("QGC WPL 110\n0\t0\t0\t16\t0\t0\t0\t0\t1\t2\tnan\t1\n", 2, "field z must be finite"),
        (
            "QGC WPL 110\n0\t0\t0\t16\t0\t0\t0\t0\t1\t2\t3\t1\n\n2\t0\t0\t16\t0\t0\t0\t0\t1\t2\t3\t1\n",
            4,
            "expected seq 1, got 2",
        ),
    ],
)
def test_malformed_lines_report_line_number(text, lineno, fragment):
    with pytest.raises(WaypointFileError) as info:
        parse_wpl(text, path="m.txt")
    assert info.value.lineno == lineno
    assert fragment in str(info.value)
    assert str(info.value).startswith(f"m.txt:{lineno}: ")


def test_load_reports_path(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text("QGC WPL 110\n0 1 0\n")
    with pytest.raises(WaypointFileError, match=r"bad\.txt:2: expected 12 fields"):
        load_wpl(path)


def test_writer_rejects_bad_sequence():
    with pytest.raises(ValueError, match="seq must count up"):
        format_wpl([MissionItem(1, 16, 0)])


def test_takeoff_altitude():
    items = parse_wpl(SQUARE)
    assert takeoff_altitude(items) == 15.0
    assert takeoff_altitude(items[:1] + items[2:]) is None
    absolute = [items[0], MissionItem(1, 22, 0, alt_m=items[0].alt_m + 12.0)]
    assert takeoff_altitude(absolute) == pytest.approx(12.0)
    assert takeoff_altitude([]) is None


def test_float32_helpers():
    wire = to_float32(12.3)
    assert wire != 12.3
    assert shortest_float32(wire) == 12.3
    assert shortest_float32(0.0) == 0.0
    assert format_param_value(15.0) == "15"
    assert format_param_value(to_float32(0.15)) == "0.15"
    assert format_param_value(-2.5) == "-2.5"
