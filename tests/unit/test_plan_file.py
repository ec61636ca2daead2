"""QGroundControl .plan files: read what QGroundControl writes, write what it reads."""

from __future__ import annotations

import json
import math

import pytest

from formats import plan as pf
from gcs_tools.waypoints import MissionItem

QGC_PLAN = {
    "fileType": "Plan",
    "groundStation": "QGroundControl",
    "version": 1,
    "geoFence": {
        "circles": [{"circle": {"center": [-35.3632, 149.1652], "radius": 150}, "inclusion": True, "version": 1}],
        "polygons": [
            {
                "inclusion": True,
                "version": 1,
                "polygon": [[-35.362, 149.164], [-35.362, 149.167], [-35.365, 149.167], [-35.365, 149.164]],
            },
            {
                "inclusion": False,
                "version": 1,
                "polygon": [[-35.3635, 149.1655], [-35.3635, 149.1660], [-35.3640, 149.1660]],
            },
        ],
        "version": 2,
    },
    "mission": {
        "cruiseSpeed": 15,
        "firmwareType": 3,
        "globalPlanAltitudeMode": 1,
        "hoverSpeed": 5,
        "plannedHomePosition": [-35.363262, 149.165237, 584],
        "vehicleType": 2,
        "version": 2,
        "items": [
            {
                "AMSLAltAboveTerrain": None,
                "Altitude": 20,
                "AltitudeMode": 1,
                "autoContinue": True,
                "command": 22,
                "doJumpId": 1,
                "frame": 3,
                "params": [0, 0, 0, None, 0, 0, 20],
                "type": "SimpleItem",
            },
            {
                "type": "ComplexItem",
                "complexItemType": "survey",
                "version": 5,
                "TransectStyleComplexItem": {
                    "Items": [
                        {
                            "autoContinue": True,
                            "command": 16,
                            "doJumpId": 2,
                            "frame": 3,
                            "params": [0, 0, 0, None, -35.3625, 149.1645, 20],
                            "type": "SimpleItem",
                        },
                        {
                            "autoContinue": True,
                            "command": 16,
                            "doJumpId": 3,
                            "frame": 3,
                            "params": [0, 0, 0, None, -35.3625, 149.1660, 20],
                            "type": "SimpleItem",
                        },
                    ]
                },
            },
            {
                "autoContinue": True,
                "command": 177,
                "doJumpId": 4,
                "frame": 2,
                "params": [2, 1, 0, 0, 0, 0, 0],
                "type": "SimpleItem",
            },
            {
                "autoContinue": True,
                "command": 20,
                "doJumpId": 5,
                "frame": 2,
                "params": [0, 0, 0, 0, 0, 0, 0],
                "type": "SimpleItem",
            },
        ],
    },
    "rallyPoints": {"points": [[-35.3640, 149.1660, 25]], "version": 2},
}


def test_reads_a_qgroundcontrol_plan():
    p = pf.parse_plan(json.dumps(QGC_PLAN))
    assert [i.command for i in p.mission] == [16, 22, 16, 16, 177, 20]
    assert (p.mission[0].lat_deg, p.mission[0].lon_deg, p.mission[0].alt_m) == (-35.363262, 149.165237, 584)
    assert math.isnan(p.mission[1].param4) and p.mission[1].alt_m == 20
    assert p.mission[4].param1 == 2.0  # doJumpId 2 is sequence 2 here
    fence = [(i.command, i.param1) for i in p.fence]
    assert fence == [(5001, 4.0)] * 4 + [(5002, 3.0)] * 3 + [(5003, 150.0)]
    assert [i.seq for i in p.fence] == list(range(8))
    assert [(i.command, i.frame, i.lat_deg, i.lon_deg, i.alt_m) for i in p.rally] == [(5100, 3, -35.364, 149.166, 25)]


def test_round_trip_write_then_read():
    p = pf.parse_plan(json.dumps(QGC_PLAN))
    text = pf.format_plan(p)
    doc = json.loads(text)
    assert doc["fileType"] == "Plan" and doc["version"] == 1
    assert doc["mission"]["items"][0]["params"][3] is None  # NaN is written as null
    q = pf.parse_plan(text)
    assert [(i.command, i.param1, i.lat_deg, i.lon_deg, i.alt_m) for i in q.mission[1:]] == [
        (i.command, i.param1, i.lat_deg, i.lon_deg, i.alt_m) for i in p.mission[1:]
    ]
    assert q.fence == p.fence and q.rally == p.rally


def test_version_1_fence_and_jump_ids_that_differ_from_sequence():
    doc = json.loads(json.dumps(QGC_PLAN))
    doc["geoFence"] = {
        "polygon": [[-35.362, 149.164], [-35.362, 149.167], [-35.365, 149.167]],
        "breachReturn": [-35.3633, 149.1653],
        "version": 1,
    }
    for it, jid in zip(doc["mission"]["items"][0:1], [10]):
        it["doJumpId"] = jid
    doc["mission"]["items"][2]["params"][0] = 10
    p = pf.parse_plan(json.dumps(doc))
    assert [i.command for i in p.fence] == [5001, 5001, 5001, 5000]
    assert p.mission[4].param1 == 1.0


@pytest.mark.parametrize(
    "mutate,words",
    [
        (lambda d: d.update(fileType="Mission"), "fileType"),
        (lambda d: d.update(version=2), "version"),
        (lambda d: d["mission"]["items"][0].update(params=[0, 0]), "params"),
        (lambda d: d["mission"]["items"][2].update(params=[99, 1, 0, 0, 0, 0, 0]), "doJumpId 99"),
        (lambda d: d["geoFence"]["polygons"][0].update(polygon=[[1, 2], [3, 4]]), "at least 3"),
        (lambda d: d["geoFence"]["circles"][0]["circle"].update(radius=-1), "radius"),
        (
            lambda d: d["mission"]["items"].append({"type": "ComplexItem", "complexItemType": "CorridorScan"}),
            "no saved Items",
        ),
        (lambda d: d["rallyPoints"]["points"].append([95, 0, 10]), "latitude"),
    ],
)
def test_bad_plans_are_refused_with_the_field(mutate, words):
    doc = json.loads(json.dumps(QGC_PLAN))
    mutate(doc)
    with pytest.raises(pf.PlanFileError, match=words):
        pf.parse_plan(json.dumps(doc))


def test_not_json_and_plan_detection(tmp_path):
    with pytest.raises(pf.PlanFileError, match="not JSON"):
        pf.parse_plan("QGC WPL 110\n")
    a = tmp_path / "x.waypoints"
    a.write_text("QGC WPL 110\n")
    b = tmp_path / "y.json"
    b.write_text(json.dumps(QGC_PLAN))
    assert not pf.is_plan_file(a) and pf.is_plan_file(b) and pf.is_plan_file(tmp_path / "z.plan")
    pf.save_plan(tmp_path / "out.plan", pf.Plan([MissionItem(0, 16, 0, lat_deg=1.0, lon_deg=2.0, alt_m=3.0)]))
    assert pf.load_plan(tmp_path / "out.plan").mission[0].alt_m == 3.0
