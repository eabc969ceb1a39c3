"""Cases: loading, setting values (arrays of tables too), checking, errors with key, file, line."""

import copy
import pickle

import pytest

import tsph
from conftest import case_path


def test_load_and_check_reports_what_the_command_prints():
    c = tsph.Case.load(case_path("bar_elastic"))
    assert c.name == "bar_elastic"
    r = c.check()
    assert (r["name"], r["kind"], r["method"], r["precision"]) == ("bar_elastic", "bar1d", "tsph", "f64")
    assert (r["n_real"], r["n_virtual"], r["steps"]) == (100, 99, 240)
    assert r["dt"] == 5e-5 and r["stable"] and r["dt_limit"] > r["dt"]
    assert r["courant"]["dx"] == pytest.approx(0.99)
    assert r["report"]["particles"] == "100 real + 99 virtual"
    assert r["text"].startswith("bar_elastic: bar1d case, method tsph, f64")
    assert "stability" in r["report"] and "run_time" in r["report"]


def test_from_toml_and_from_dict_give_the_same_case():
    text = open(case_path("bar_perzyna_n0")).read()
    a = tsph.Case.from_toml(text, file="n0.toml")
    assert a.name == "n0"
    d = a.to_dict()
    assert d["material"]["model"] == "perzyna"
    b = tsph.Case.from_dict(d, file="n0.toml")
    assert b.to_dict() == d
    assert a.check()["n_real"] == b.check()["n_real"] == 100


def test_set_plain_and_array_entries():
    c = tsph.Case.load(case_path("block3d_pulse"))
    c.set("material.young", 9e7)
    assert c.get("material.young") == 9e7
    c.set("boundary[5].normal", -2.5)
    assert c.get("boundary[5].normal") == -2.5
    c.set("boundary[5].time.duration", 1e-3)
    assert c.get("boundary[5].time") == {"shape": "pulse", "duration": 1e-3}
    assert [k for k, _ in c.sets] == ["material.young", "boundary[5].normal", "boundary[5].time.duration"]
    # The text written back carries the sets; the original file is untouched.
    again = tsph.Case.from_toml(c.to_toml(), file="block3d_pulse.toml")
    assert again.get("boundary[5].normal") == -2.5
    assert tsph.Case.load(case_path("block3d_pulse")).get("boundary[5].normal") == -1.0
    # Copies and pickles keep everything.
    for d in (c.copy(), copy.deepcopy(c), pickle.loads(pickle.dumps(c))):
        assert d.to_dict() == c.to_dict() and d.file == c.file
    # One past the last entry appends one.
    c.set("probe[3]", {"name": "vy_top", "field": "vy", "x": 0.125, "y": 1.0, "z": 0.125})
    assert c.get("probe[3].name") == "vy_top"
    assert c.check()["n_real"] == 11 * 41 * 11


def test_numpy_values_are_taken():
    np = pytest.importorskip("numpy")
    c = tsph.Case.load(case_path("bar_elastic"))
    c.set("material.young", np.float64(9e7))
    c.set("geometry.particles", np.int64(50))
    assert c.get("material.young") == 9e7 and c.get("geometry.particles") == 50
    assert c.check()["n_real"] == 50


def test_errors_carry_key_file_and_line():
    path = case_path("bar_elastic")
    text = open(path).read().replace("young = 8.0e7", "young = -8.0e7")
    with pytest.raises(tsph.CaseError) as e:
        tsph.Case.from_toml(text, file="neg.toml").check()
    assert e.value.key == "material.young"
    assert e.value.file == "neg.toml" and e.value.line == text.splitlines().index(
        next(l for l in text.splitlines() if l.startswith("young"))) + 1
    assert "must be positive" in e.value.message
    assert str(e.value) == f"neg.toml:{e.value.line}: {e.value.message}"

    c = tsph.Case.load(path)
    with pytest.raises(tsph.CaseError) as e:
        c.set("material.yung", 1.0)
    assert e.value.key == "material.yung" and "unknown field" in e.value.message
    assert c.sets == []  # the case is as it was

    c.set("time.dt", -1.0)
    with pytest.raises(tsph.CaseError) as e:
        c.check()
    assert e.value.key == "time.dt" and e.value.line is None and e.value.location == "--set time.dt"

    with pytest.raises(tsph.CaseError) as e:
        tsph.Case.load(case_path("block3d_pulse")).set("boundary[9].normal", 1.0)
    assert e.value.key == "boundary[9].normal" and "6 entries" in e.value.message

    b = tsph.Case.load(case_path("block3d_pulse"))
    b.set("boundary[0].normal", 1.0)  # a symmetry face takes no value
    with pytest.raises(tsph.CaseError) as e:
        tsph.Run(b)
    assert e.value.key == "boundary[0].normal" and "symmetry" in e.value.message

    with pytest.raises(tsph.CaseError) as e:
        tsph.Case.load("/nonexistent/case.toml")
    assert e.value.file == "/nonexistent/case.toml" and "cannot read" in e.value.message

    with pytest.raises(tsph.CaseError) as e:
        tsph.Case.from_toml("[case]\nkind = 'bar1d'\n[geometry\n")
    assert e.value.file == "case.toml"
    assert issubclass(tsph.CaseError, ValueError)
