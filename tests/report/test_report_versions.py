"""The report's header names the library versions its runs were made with."""

from _report_folders import write_metrics

from comotion.report import write_report


def test_a_report_of_runs_made_with_different_versions_says_so(tmp_path):
    write_metrics(tmp_path, "G-fig7", versions={"comotion": "0.1.0", "mujoco": "3.3.7"})
    write_metrics(tmp_path, "K-stab", versions={"comotion": "0.1.0", "mujoco": "4.2.0"})
    page = write_report(tmp_path).read_text()
    assert ('<p class="stale" id="versions">the sections were made with different versions: '
            "mujoco 3.3.7 | mujoco 4.2.0</p>") in page
