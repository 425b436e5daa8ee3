"""Dispersion campaigns: reproducible seeds, shards, the CLI's lines, a local Dask cluster, aggregation."""
import json
import os
import stat
import subprocess
import threading

import pytest

import lunarsite
from lunarsite import campaign

SPEC = {"seed": 42, "cases": 40,
        "variables": {"m0": {"normal": {"mean": 400.0, "sd": 4.0}},
                      "m_min": {"uniform": {"low": 97.0, "high": 103.0}},
                      "isp": {"truncated_normal": {"mean": 200.0, "sd": 3.0, "low": 193.0, "high": 207.0}},
                      "thrust_scale": {"normal": {"mean": 1.0, "sd": 0.01}},
                      "h0": {"normal": {"mean": 20000.0, "sd": 150.0}}}}
# The bundled map with a coarse mesh tolerance: each case's reach in well under a second.
OPTS = {"mesh_tolerance": 1e-4}


@pytest.fixture(scope="module")
def mission(root):
    return str(root / "data/campaign_crater_field.yaml")


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("spec") / "spec.yaml"
    p.write_text(json.dumps(SPEC))
    return str(p)


@pytest.fixture(scope="module")
def serial(mission, spec_file):
    return campaign.run_serial(mission, spec_file, range(20), **OPTS)


def cli_lines(site_decider, mission, spec_file, cases, tmp_path):
    out = tmp_path / f"cases_{cases}.jsonl"
    p = subprocess.run([site_decider, "--map", mission, "--dispersions", spec_file, "--cases", cases, "--jsonl",
                        str(out), "--mesh-tolerance", "1e-4", "--quiet"], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    return out.read_text()


def test_a_case_alone_gives_the_same_bytes(mission, spec_file, serial):
    again = campaign.run_serial(mission, spec_file, [7, 3], **OPTS)
    assert again.lines == [serial.lines[7], serial.lines[3]]
    rec = serial.records[7]
    assert rec["case"] == 7 and set(rec["inputs"]) == set(SPEC["variables"])
    assert rec["inputs"] != serial.records[8]["inputs"]
    # Another master seed draws other values.
    other = campaign.run_serial(mission, dict(SPEC, seed=43), [7], **OPTS)
    assert other.records[0]["inputs"] != rec["inputs"]


def test_the_cli_writes_the_same_lines_and_shards_make_the_whole(site_decider, mission, spec_file, serial, tmp_path):
    whole = cli_lines(site_decider, mission, spec_file, "0-9", tmp_path)
    assert whole == "".join(serial.lines[:10])
    a = cli_lines(site_decider, mission, spec_file, "0-3", tmp_path)
    b = cli_lines(site_decider, mission, spec_file, "4-9", tmp_path)
    assert a + b == whole
    assert cli_lines(site_decider, mission, spec_file, "12", tmp_path) == serial.lines[12]


def test_to_jsonl_writes_the_clis_bytes_whole_through_links_and_fifos(serial, tmp_path, monkeypatch):
    c = campaign.Campaign(serial.lines[:3])
    out = tmp_path / "c.jsonl"
    out.write_text("old")
    os.chmod(out, 0o640)
    c.to_jsonl(out)
    assert out.read_text() == "".join(serial.lines[:3])
    assert stat.S_IMODE(os.stat(out).st_mode) == 0o640  # the file's mode kept
    link = tmp_path / "link.jsonl"
    os.symlink(out, link)
    campaign.Campaign(serial.lines[:1]).to_jsonl(link)
    assert os.path.islink(link) and out.read_text() == serial.lines[0]  # the link stays, its target is written
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    got = {}
    reader = threading.Thread(target=lambda: got.update(text=open(fifo).read()))
    reader.start()
    c.to_jsonl(fifo)
    reader.join(timeout=30)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and got["text"] == "".join(serial.lines[:3])
    # A write that fails (the disk full at its fsync) leaves the old file and no temporary file behind.
    def full(fd):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError):
        c.to_jsonl(out)
    monkeypatch.undo()
    assert out.read_text() == serial.lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.jsonl", "fifo", "link.jsonl"]


def test_twenty_cases_on_a_local_dask_cluster_equal_the_serial_run(mission, spec_file, serial):
    dask = campaign.run(mission, spec_file, range(20), **OPTS)
    assert dask.workers == (os.cpu_count() or 1)
    assert dask.lines == serial.lines


def test_the_draws_follow_their_distributions(mission, serial):
    d = campaign.draws(SPEC | {"cases": 2000})
    assert d[7] == serial.records[7]["inputs"]  # the draws alone are the cases' inputs
    m_min = [r["m_min"] for r in d]
    m0 = [r["m0"] for r in d]
    isp = [r["isp"] for r in d]
    assert all(97.0 <= v < 103.0 for v in m_min) and abs(sum(m_min) / 2000 - 100.0) < 0.2
    mean = sum(m0) / 2000
    sd = (sum((v - mean) ** 2 for v in m0) / 1999) ** 0.5
    assert abs(mean - 400.0) < 0.4 and 3.7 < sd < 4.3
    assert all(193.0 <= v <= 207.0 for v in isp) and abs(sum(isp) / 2000 - 200.0) < 0.3


def test_a_mission_with_a_given_radius_is_refused(root):
    with pytest.raises(lunarsite.InvalidParameter) as e:
        campaign.run_serial(str(root / "data/dense_craters.yaml"), SPEC, [0])
    assert e.value.field == "reachable.radius"


def test_aggregation_and_figures(serial, tmp_path):
    prob = serial.site_probability()
    assert sum(prob.values()) == pytest.approx(sum(r["chosen"] is not None for r in serial.records) / 20)
    pct = serial.percentiles()
    assert pct["reach_km"][5] <= pct["reach_km"][50] <= pct["reach_km"][95]
    assert 9.0 < pct["reach_km"][50] < 13.0
    assert all(r["reach"]["fuel_margin_kg"] is not None for r in serial.records)
    assert serial.cannot_land() == []
    assert sum(serial.outcomes().values()) == 20
    for ext in ("png", "svg"):
        serial.site_map(tmp_path / f"sites.{ext}")
        serial.histograms(tmp_path / f"hist.{ext}")
        assert (tmp_path / f"sites.{ext}").stat().st_size > 1000


def test_cases_that_cannot_land_and_invalid_draws_are_outcomes(mission):
    spec = {"seed": 1, "cases": 3, "variables": {"m_min": {"uniform": {"low": 399.0, "high": 399.9}},
                                                 "m0": {"uniform": {"low": 400.0, "high": 400.0}}}}
    c = campaign.run_serial(mission, spec, time_limit=60, **OPTS)
    assert c.cannot_land() == [0, 1, 2] and set(c.outcomes()) == {"reach_failed"}
    bad = campaign.run_serial(mission, {"seed": 1, "cases": 1, "variables": {"m_min": {"uniform": {"low": 500.0, "high": 500.0}}}})
    assert bad.records[0]["status"] == "invalid_case" and "m_min" in bad.records[0]["reason"]


def test_spec_errors_name_the_line_and_key(tmp_path, mission):
    p = tmp_path / "bad.yaml"
    p.write_text("seed: 1\ncases: 10\nvariables:\n  m0: {normal: {mean: 400, sd: -1}}\n")
    with pytest.raises(lunarsite.ScenarioError) as e:
        campaign.spec_info(str(p))
    assert e.value.line == 4 and e.value.key == "variables.m0.normal.sd"
    with pytest.raises(ValueError):
        campaign.run_serial(mission, SPEC, [40])  # outside the campaign's 0-39


def test_a_moving_landers_line_carries_its_footprint_and_its_cost(root, tmp_path):
    # The bundled moving lander at 8 m/s east, a loose footprint tolerance and 24 candidates: its case's
    # line summarises the footprint that lunarsite.plan solves for the same lander, cost included.
    text = ((root / "data/moving_lander.yaml").read_text()
            .replace("footprint_tolerance: 1.0e-3", "footprint_tolerance: 0.05").replace("candidates: 120", "candidates: 24"))
    assert "footprint_tolerance: 0.05" in text and "candidates: 24" in text
    mission = tmp_path / "moving.yaml"
    mission.write_text(text)
    spec = {"seed": 3, "cases": 1, "variables": {"velocity_east": {"uniform": {"low": 8.0, "high": 8.0}},
                                                 "velocity_north": {"uniform": {"low": 0.0, "high": 0.0}}}}
    line = campaign.run_serial(str(mission), spec, mesh_tolerance=1e-3).records[0]
    assert line["status"] == "chosen" and line["inputs"] == {"velocity_east": 8.0, "velocity_north": 0.0}
    same = tmp_path / "same.yaml"
    same.write_text(text.replace("velocity: [-24.0, 18.0, 0.0]", "velocity: [8.0, 0.0, 0.0]"))
    assert "velocity: [8.0, 0.0, 0.0]" in same.read_text()
    fp = lunarsite.plan(str(same), mesh_tolerance=1e-3).footprint
    got = line["footprint"]
    assert set(got) == {"status", "recentred", "ahead_km", "behind_km", "across_km", "bearing_solves", "iterations"}
    assert got == {k: fp[k] for k in got}
    assert got["bearing_solves"] >= 3 and got["iterations"] > got["bearing_solves"] and got["recentred"] is False


def test_a_spec_dicts_errors_name_the_key_not_a_line():
    with pytest.raises(lunarsite.ScenarioError) as e:
        campaign.spec_info({"seed": 1, "cases": 10, "variables": {"m0": {"normal": {"mean": 400, "sd": -1}}}})
    assert e.value.file == "<dict>" and e.value.key == "variables.m0.normal.sd" and e.value.line == 0
    assert str(e.value).startswith("<dict>: 'variables.m0.normal.sd': must be >= 0"), str(e.value)
