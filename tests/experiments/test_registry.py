"""The experiment registry, --set parsing and the runner's outputs."""

import dataclasses
import datetime
import json
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

import comotion
from comotion import InvalidInputError, UnknownNameError
from comotion.experiments import (
    Check,
    ExperimentResult,
    get_experiment,
    list_experiments,
    param,
    params_as_dict,
    parse_overrides,
    run_experiment,
    run_experiments,
    sort_key,
    verdict,
)
from comotion.experiments._params import with_overrides
from comotion.report import write_report


def test_foundation_experiments_are_registered():
    ids = [e.id for e in list_experiments()]
    assert {"DMP-imitation", "K-dmp"} <= set(ids)
    assert ids.index("DMP-imitation") < ids.index("K-dmp")


def test_unknown_id_names_the_known_ones():
    with pytest.raises(UnknownNameError, match="unknown experiment id 'G-fig99'; known ids: "):
        get_experiment("G-fig99")
    # an unhashable id used to leak TypeError
    with pytest.raises(UnknownNameError, match=r"^unknown experiment id \['G-fig7'\]; known ids: "):
        get_experiment(["G-fig7"])


def test_overrides_are_type_checked_against_defaults():
    experiment = get_experiment("DMP-imitation")
    params = experiment.resolve_params({"n_weights_per_dim": "12", "noise_m": "0.001",
                                        "goal_shift_m": "[0, 0, 0.1]"})
    assert params.n_weights_per_dim == 12 and params.noise_m == 0.001
    assert params.goal_shift_m == [0.0, 0.0, 0.1]
    with pytest.raises(InvalidInputError, match="parameter n_weights_per_dim of DMP-imitation"
                       " must be of type int \\(default 30\\), got 'many'"):
        experiment.resolve_params({"n_weights_per_dim": "many"})
    with pytest.raises(UnknownNameError, match="experiment DMP-imitation has no parameter 'nope'"):
        experiment.resolve_params({"nope": "1"})


def test_parse_overrides():
    assert parse_overrides(["a=1", " b = x=y "]) == {"a": "1", "b": "x=y"}
    with pytest.raises(InvalidInputError, match="--set takes NAME=VALUE, got 'oops'"):
        parse_overrides(["oops"])


def test_checks_compare_honestly():
    assert Check.at_most("e", 0.002, 0.003).holds
    assert not Check.at_most("e", 0.004, 0.003).holds
    assert Check.at_least("r", 5.0, 5.0).holds
    assert Check.close("f", 0.0628, 0.062813, rtol=0.01).holds
    assert not Check.close("f", 0.07, 0.062813, rtol=0.01).holds
    assert Check.true("q", False).to_dict()["holds"] is False


def test_run_writes_metrics_and_figures_and_the_report_reads_them(tmp_path):
    records = run_experiments(["K-dmp"], quick=True, out_dir=tmp_path)
    assert not (tmp_path / "report.html").exists()  # the caller writes the report
    write_report(tmp_path)
    metrics = json.loads((tmp_path / "K-dmp" / "metrics.json").read_text())
    assert metrics["id"] == "K-dmp" and metrics["quick"] is True
    assert set(metrics) >= {"id", "title", "params", "reported", "measured", "checks", "holds"}
    assert metrics["holds"] == all(c["holds"] for c in metrics["checks"])
    assert records[0].holds == metrics["holds"]
    assert records[0].verdict == verdict(metrics) == (
        "reproduces" if metrics["holds"] else "does not reproduce")
    run = metrics["run"]
    assert set(run) == {"started", "version", "versions", "seed", "quick"}
    assert run["versions"] == comotion.versions()
    assert run["quick"] is True and run["seed"] == metrics["seed"]
    assert run["version"] == comotion.__version__
    started = datetime.datetime.fromisoformat(run["started"])
    assert started.utcoffset() == datetime.timedelta(0)
    assert metrics["params"] == params_as_dict(get_experiment("K-dmp").quick)
    assert metrics["media"] == []
    for figure in metrics["figures"]:
        assert (tmp_path / "K-dmp" / figure).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (tmp_path / "report.html").read_text()
    assert "K-dmp" in report and "<img" in report


def test_an_experiment_error_is_recorded_and_others_survive(tmp_path, monkeypatch):
    experiment = get_experiment("K-dmp")

    def broken(params, ctx):
        raise RuntimeError("boom")

    from comotion.experiments import _registry

    monkeypatch.setitem(_registry._REGISTRY, "K-dmp",
                        type(experiment)(experiment.id, experiment.title, broken,
                                         experiment.params, experiment.quick,
                                         experiment.reported, experiment.source))
    record = run_experiment("K-dmp", out_dir=tmp_path, catch=True)
    assert record.failed and record.metrics["error"] == "RuntimeError: boom"
    assert json.loads((tmp_path / "K-dmp" / "metrics.json").read_text())["holds"] is False


@dataclasses.dataclass(frozen=True)
class ToyParams:
    flag: bool = False
    count: int = param(3, ge=1)
    gain: float = param(0.5, gt=0.0, le=1.0)
    free: float = -2.0
    label: str = "a"
    values: list[float] = param([1.0, 2.0])
    pair: tuple[int, ...] = (1, 2)
    nested: list[list[float]] = param([[0.0, 1.0]])
    maybe: float | None = None


@given(flag=st.booleans(), count=st.integers(1, 10**6),
       gain=st.floats(1e-6, 1.0), free=st.floats(-1e9, 1e9),
       label=st.text(st.characters(blacklist_categories=("Cs",)), max_size=8),
       values=st.lists(st.floats(-1e3, 1e3), max_size=4),
       pair=st.lists(st.integers(-9, 9), max_size=3))
def test_set_strings_parse_by_field_type_and_round_trip(flag, count, gain, free, label, values,
                                                        pair):
    overrides = {"flag": str(flag).lower(), "count": str(count), "gain": repr(gain),
                 "free": repr(free), "label": label, "values": json.dumps(values),
                 "pair": json.dumps(pair)}
    params = with_overrides("toy", ToyParams(), overrides)
    assert params == ToyParams(flag, count, gain, free, label, values, tuple(pair))
    again = with_overrides("toy", ToyParams(), {k: json.dumps(v) if not isinstance(v, str) else v
                                                 for k, v in params_as_dict(params).items()})
    assert again == params


def test_nested_optional_and_non_string_overrides_are_typed():
    params = with_overrides("toy", ToyParams(), {"nested": "[[1, 2], [3, 4.5]]", "maybe": "null",
                                                 "values": [1, 2], "count": 7})
    assert params.nested == [[1.0, 2.0], [3.0, 4.5]] and params.maybe is None
    assert params.values == [1.0, 2.0] and all(type(v) is float for v in params.values)
    assert with_overrides("toy", ToyParams(), {"maybe": "2"}).maybe == 2.0
    with pytest.raises(InvalidInputError, match=r"parameter pair of toy must be of type"
                       r" tuple\[int, \.\.\.\] \(default \(1, 2\)\), got '\[1.5\]'"):
        with_overrides("toy", ToyParams(), {"pair": "[1.5]"})
    with pytest.raises(InvalidInputError, match="parameter flag of toy must be of type bool"):
        with_overrides("toy", ToyParams(), {"flag": "maybe"})


@pytest.mark.parametrize(("overrides", "message"), [
    ({"gain": "inf"}, "parameter gain of toy must be > 0 and <= 1, got inf"),
    ({"gain": "0"}, "parameter gain of toy must be > 0 and <= 1, got 0.0"),
    ({"count": "0"}, "parameter count of toy must be >= 1 and finite, got 0"),
    ({"free": "-inf"}, "parameter free of toy must be finite, got -inf"),
    ({"values": "[1, 1e999]"}, "parameter values of toy must be finite, got inf"),
    ({"free": "nan"}, "parameter free of toy must be of type float (default -2.0), got 'nan'"),
])
def test_values_outside_a_bound_are_refused_naming_the_param_and_bound(overrides, message):
    with pytest.raises(InvalidInputError) as error:
        with_overrides("toy", ToyParams(), overrides)
    assert str(error.value) == message


def test_experiment_bounds_refuse_inf_and_negative_noise_before_anything_runs(tmp_path):
    with pytest.raises(InvalidInputError, match="^parameter k of G-fig12-13 must be > 0 and "
                       "<= 100000 N/m, got inf$"):
        run_experiments(["G-fig12-13", "G-fig7"], overrides={"k": "inf"}, out_dir=tmp_path)
    with pytest.raises(InvalidInputError, match="^parameter noise of G-fig7 must be >= 0 and"
                       " <= 0.1 m, got -1.0$"):
        get_experiment("G-fig7").resolve_params({"noise": "-1"})
    assert not list(tmp_path.iterdir())


def test_every_experiment_has_typed_params_and_a_quick_variant_of_the_same_type():
    for experiment in list_experiments():
        assert dataclasses.is_dataclass(experiment.params), experiment.id
        assert type(experiment.quick) is type(experiment.params), experiment.id
        assert experiment.resolve_params() == experiment.params
        assert experiment.resolve_params(quick=True) == experiment.quick
        with pytest.raises(dataclasses.FrozenInstanceError):
            experiment.params.__setattr__(dataclasses.fields(experiment.params)[0].name, 1)


def test_helper_modules_are_not_discovered_as_experiments():
    import pkgutil

    import comotion.experiments as package

    modules = {m.name for m in pkgutil.iter_modules(package.__path__)}
    experiment_modules = {e.run.__module__.rsplit(".", 1)[1] for e in list_experiments()}
    assert experiment_modules == {name for name in modules if not name.startswith("_")}


def test_sort_key_orders_papers_then_figures_then_physics():
    ids = ["V-fig4", "G-fig10-11", "G-fig5-physics", "G-fig2", "K-dmp", "DMP-imitation",
           "G-stab", "S-plan"]
    assert sorted(ids, key=sort_key) == ["DMP-imitation", "G-stab", "G-fig2", "G-fig10-11",
                                         "G-fig5-physics", "K-dmp", "S-plan", "V-fig4"]
    assert [e.id for e in list_experiments()] == sorted((e.id for e in list_experiments()),
                                                         key=sort_key)


def test_verdict_of_metrics():
    assert verdict({"holds": True}) == "reproduces"
    assert verdict({"holds": False}) == "does not reproduce"
    assert verdict({"holds": False, "error": "RuntimeError: boom"}) == "error"


PNG = b"\x89PNG\r\n\x1a\n" + b"0" * 8


def test_media_are_written_next_to_the_figures_and_listed(tmp_path, monkeypatch):
    experiment = get_experiment("V-fig4")

    def with_media(params: Any, ctx: Any) -> ExperimentResult:
        return ExperimentResult({"x": 1.0}, [Check.true("ok", True)],
                                media={"scene.png": PNG, "clip.webm": b"\x1aE\xdf\xa3"})

    from comotion.experiments import _registry

    monkeypatch.setitem(_registry._REGISTRY, "V-fig4", dataclasses.replace(experiment,
                                                                          run=with_media))
    record = run_experiment("V-fig4", quick=True, out_dir=tmp_path)
    metrics = json.loads((tmp_path / "V-fig4" / "metrics.json").read_text())
    assert metrics["media"] == record.metrics["media"] == [
        {"name": "scene", "file": "scene.png", "kind": "image"},
        {"name": "clip", "file": "clip.webm", "kind": "video"}]
    assert (tmp_path / "V-fig4" / "scene.png").read_bytes() == PNG
    assert (tmp_path / "V-fig4" / "clip.webm").read_bytes() == b"\x1aE\xdf\xa3"


@pytest.mark.parametrize(("media", "message"), [
    ({"../up.png": PNG}, "media name must be a plain file name ending in one of .png, .jpg,"
                         " .mp4, .webm, got '../up.png'"),
    ({"notes.txt": b""}, "media name must be a plain file name ending in one of .png, .jpg,"
                         " .mp4, .webm, got 'notes.txt'"),
    ({"a.png": "text"}, "media 'a.png' must be bytes, got str"),
])
def test_bad_media_are_refused(media, message):
    with pytest.raises(InvalidInputError) as error:
        ExperimentResult({}, [], media=media)
    assert str(error.value) == message
