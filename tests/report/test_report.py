"""The HTML report: runs, earlier-run flags, media elements, contents links, old files."""

import datetime
import json
import re

import pytest
from _report_folders import NOW, write_metrics

import comotion.render
from comotion import FileFormatError, InvalidInputError
from comotion.report import earlier_runs, load_metrics, write_report

HOUR = datetime.timedelta(hours=1)


def _section(page, experiment_id):
    match = re.search(rf'<section id="{re.escape(experiment_id)}".*?</section>', page, re.S)
    assert match, f"no section {experiment_id}"
    return match.group(0)


def test_section_from_an_earlier_run_is_flagged_with_its_date(tmp_path):
    """`reproduce K-stab --out rc` over a folder holding an older G-fig7."""
    write_metrics(tmp_path, "G-fig7", started=NOW - 2 * HOUR)
    write_metrics(tmp_path, "K-stab", started=NOW)
    page = write_report(tmp_path).read_text()
    old, new = _section(page, "G-fig7"), _section(page, "K-stab")
    assert "from an earlier run: 2026-12-15 01:30:00 UTC" in old
    assert 'class="experiment earlier"' in old
    assert "from an earlier run" not in new
    assert "run 2026-12-15 03:30:00 UTC; comotion 0.1.0; seed 7; quick variant" in new


def test_one_batch_run_is_current_as_a_whole(tmp_path):
    write_metrics(tmp_path, "G-fig7", started=NOW, elapsed_s=30.0)
    write_metrics(tmp_path, "K-stab", started=NOW + datetime.timedelta(seconds=35))
    write_metrics(tmp_path, "K-dmp", started=NOW + datetime.timedelta(seconds=50))
    assert earlier_runs(load_metrics(tmp_path)) == set()
    assert "from an earlier run" not in write_report(tmp_path).read_text()


def test_current_ids_given_by_the_runner_decide(tmp_path):
    write_metrics(tmp_path, "G-fig7", started=NOW)
    write_metrics(tmp_path, "K-stab", started=NOW)
    assert earlier_runs(load_metrics(tmp_path), current=["K-stab"]) == {"G-fig7"}
    page = write_report(tmp_path, current=["K-stab"]).read_text()
    assert "from an earlier run" in _section(page, "G-fig7")
    with pytest.raises(InvalidInputError, match="^current must be a collection of experiment "
                                                "ids, not a str$"):
        write_report(tmp_path, current="K-stab")


def test_files_without_run_or_media_are_shown_and_older_than_timed_ones(tmp_path):
    write_metrics(tmp_path, "G-fig7", legacy=True)
    write_metrics(tmp_path, "K-stab", started=NOW)
    page = write_report(tmp_path).read_text()
    assert "from an earlier run: date unknown" in _section(page, "G-fig7")
    assert "run date unknown; comotion 0.1.0; seed 7" in _section(page, "G-fig7")


def test_only_legacy_files_flag_nothing(tmp_path):
    write_metrics(tmp_path, "G-fig7", legacy=True)
    write_metrics(tmp_path, "K-stab", legacy=True)
    assert "from an earlier run" not in write_report(tmp_path).read_text()


def test_media_become_images_and_one_video_with_fallback_sources_and_poster(tmp_path):
    write_metrics(tmp_path, "G-fig8-9-physics",
                  media=["keyframes.png", "last_epoch.mp4", "last_epoch.webm", "last_epoch.png"])
    section = _section(write_report(tmp_path).read_text(), "G-fig8-9-physics")
    assert '<img src="G-fig8-9-physics/keyframes.png"' in section
    videos = re.findall(r"<video.*?</video>", section, re.S)
    assert len(videos) == 1
    video = videos[0]
    assert "controls muted" in video and 'poster="G-fig8-9-physics/last_epoch.png"' in video
    sources = re.findall(r'<source src="([^"]+)" type="([^"]+)">', video)
    assert sources == [("G-fig8-9-physics/last_epoch.webm", "video/webm"),
                       ("G-fig8-9-physics/last_epoch.mp4", "video/mp4")]


def test_every_internal_link_has_its_target(tmp_path):
    for experiment_id in ("G-fig7", "K-stab", "G-fig8-9-physics"):
        write_metrics(tmp_path, experiment_id)
    page = write_report(tmp_path).read_text()
    targets = set(re.findall(r'id="([^"]+)"', page))
    links = re.findall(r'href="#([^"]+)"', page)
    assert {"G-fig7", "K-stab", "G-fig8-9-physics", "contents"} <= set(links)
    assert set(links) <= targets


def test_summary_lists_every_metrics_file_in_registry_order(tmp_path):
    write_metrics(tmp_path, "K-stab", holds=False)
    write_metrics(tmp_path, "G-fig7")
    write_metrics(tmp_path, "zz-unknown")
    page = write_report(tmp_path).read_text()
    table = re.search(r'<table id="summary">.*?</table>', page, re.S).group(0)
    ids = re.findall(r'<tr><td><a href="#[^"]+">([^<]+)</a>', table)
    assert ids == ["G-fig7", "K-stab", "zz-unknown"]
    rows = dict(re.findall(r'<tr><td><a href="#[^"]+">([^<]+)</a>(.*?)</tr>', table))
    assert "does not reproduce" in rows["K-stab"]
    assert "reproduces" in rows["G-fig7"] and "does not" not in rows["G-fig7"]


def test_bad_media_list_is_a_file_format_error(tmp_path):
    write_metrics(tmp_path, "G-fig7")
    path = tmp_path / "G-fig7" / "metrics.json"
    metrics = json.loads(path.read_text())
    metrics["media"] = [{"file": "../escape.png"}]
    path.write_text(json.dumps(metrics))
    with pytest.raises(FileFormatError, match=r"'media' must be a list of objects whose 'file' "
                                              r"is a plain file name$"):
        write_report(tmp_path)


def test_missing_gl_is_said_in_one_line(tmp_path, monkeypatch):
    write_metrics(tmp_path, "G-fig7")
    monkeypatch.setattr(comotion.render, "gl_available", lambda: False)
    page = write_report(tmp_path).read_text()
    lines = re.findall(r'<p class="stale" id="no-gl">(.*?)</p>', page)
    assert lines == ["no GL backend: install libegl1 libgl1-mesa-dri (EGL) or libosmesa6 "
                     "(OSMesa); the physics sections have no rendered pictures."]
