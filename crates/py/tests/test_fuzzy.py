"""frta.fuzzy: the presets, FLL and FIS, evaluation over arrays, and pyfuzzylite's examples."""

import math
import os
import pathlib

import numpy as np
import pytest

import frta
from frta.fuzzy import Engine, presets

try:
    from hypothesis import given, settings, strategies as st
except ImportError:  # pragma: no cover
    given = None

TIPPER = """Engine: tipper
InputVariable: service
  enabled: true
  range: 0.000 10.000
  lock-range: false
  term: poor Gaussian 0.000 1.500
  term: good Gaussian 5.000 1.500
  term: excellent Gaussian 10.000 1.500
OutputVariable: tip
  enabled: true
  range: 0.000 30.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  lock-previous: false
  term: cheap Triangle 0.000 5.000 10.000
  term: average Triangle 10.000 15.000 20.000
  term: generous Triangle 20.000 25.000 30.000
RuleBlock: mamdani
  enabled: true
  conjunction: none
  disjunction: none
  implication: Minimum
  activation: General
  rule: if service is poor then tip is cheap
  rule: if service is good then tip is average
  rule: if service is excellent then tip is generous
"""


def test_presets_have_the_papers_variables():
    e = presets.frta()
    assert e.input_names == ["distance", "affinity"]
    assert e.output_names == ["capability"]
    for p in (presets.frta(), presets.table_d(), presets.fia()):
        y = p.eval(np.array([[0.1, 0.9], [0.9, 0.1]]))
        assert y.shape == (2, 1) and y.dtype == np.float64
        assert np.all((0 <= y) & (y <= 1))
    # Near and well suited beats far and badly suited.
    y = e.eval(np.array([[0.1, 0.9], [0.9, 0.1]]))
    assert y[0, 0] > y[1, 0]


def test_one_point_is_a_1d_array_and_a_batch_is_2d():
    e = Engine.from_fll(TIPPER)
    one = e.eval(np.array([5.0]))
    assert one.shape == (1,)
    batch = e.eval(np.array([[5.0], [1.0], [9.0]]))
    assert batch.shape == (3, 1)
    assert batch[0, 0] == one[0]
    # Lists and integer arrays are converted.
    assert e.eval([5]).tolist() == one.tolist()
    assert e.eval(np.array([[5], [1], [9]], dtype=np.int32)).tolist() == batch.tolist()
    # Strided input reads as its values.
    wide = np.array([[5.0, 0.0], [1.0, 0.0], [9.0, 0.0]])[:, :1]
    assert e.eval(wide).tolist() == batch.tolist()


def test_exact_differs_from_sampled_by_little_and_is_the_exact_centroid():
    e = Engine.from_fll(TIPPER)
    x = np.linspace(0, 10, 41).reshape(-1, 1)
    sampled, exact = e.eval(x), e.eval(x, exact=True)
    assert np.max(np.abs(sampled - exact)) < 0.5
    assert not np.array_equal(sampled, exact)
    # The middle is symmetric: the exact centroid is 15 to the last digits.
    assert abs(e.eval([5.0], exact=True)[0] - 15.0) < 1e-9


def test_nan_in_nan_out_row_by_row():
    e = presets.frta()
    y = e.eval(np.array([[0.2, 0.8], [math.nan, 0.5], [0.5, 0.5]]))
    assert math.isnan(y[1, 0])
    assert not math.isnan(y[0, 0]) and not math.isnan(y[2, 0])
    assert math.isnan(e.eval([0.1, math.nan])[0])


def test_large_batches_equal_small_ones():
    e = presets.frta()
    rng = np.random.default_rng(3)
    x = rng.random((5000, 2))
    whole = e.eval(x)
    parts = np.vstack([e.eval(x[i : i + 100]) for i in range(0, 5000, 100)])
    assert np.array_equal(whole, parts)


def test_fll_and_fis_round_trip():
    e = Engine.from_fll(TIPPER)
    again = Engine.from_fll(e.to_fll())
    x = np.linspace(0, 10, 11).reshape(-1, 1)
    assert np.array_equal(e.eval(x), again.eval(x))
    fis = presets.frta().to_fis()
    assert "[System]" in fis
    f = Engine.from_fis(fis)
    assert f.input_names == ["distance", "affinity"]


def test_files_by_str_and_pathlike(tmp_path):
    p = tmp_path / "tipper.fll"
    p.write_text(TIPPER)
    a, b = Engine.from_fll_file(p), Engine.from_fll_file(str(p))
    assert a.eval([3.0]).tolist() == b.eval([3.0]).tolist()
    q = tmp_path / "frta.fis"
    q.write_text(presets.frta().to_fis())
    assert Engine.from_fis_file(q).output_names == ["capability"]
    with pytest.raises(FileNotFoundError):
        Engine.from_fll_file(tmp_path / "absent.fll")


def test_bad_files_and_inputs_raise_fuzzy_error_with_the_line():
    with pytest.raises(frta.FuzzyError) as e:
        Engine.from_fll("Engine: x\nInputVariable: a\n  range: 0 1\n  term: t Triangle 0 nope 1\n")
    assert e.value.line == 4
    assert isinstance(e.value, ValueError)
    with pytest.raises(frta.FuzzyError):
        Engine.from_fis("[System]\nName='x'\nNumInputs=abc\n")
    e = presets.frta()
    for bad in (np.zeros(3), np.zeros((4, 3)), np.zeros((2, 2, 2)), np.array(["a", "b"]), [[1.0], [2.0, 3.0]]):
        with pytest.raises(frta.FuzzyError):
            e.eval(bad)
    with pytest.raises(frta.FuzzyError) as err:
        e.eval(np.zeros((4, 3)))
    assert err.value.line is None
    with pytest.raises(frta.FuzzyError):
        e.eval([math.inf, 0.5])
    with pytest.raises(frta.FuzzyError):
        e.eval(np.array([1 + 2j, 0.5]))


if given is not None:

    @settings(max_examples=60, deadline=None)
    @given(st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=40))
    def test_a_batch_is_its_rows_evaluated_one_by_one(rows):
        e = presets.frta()
        x = np.array(rows, dtype=np.float64)
        batch = e.eval(x)
        for i, r in enumerate(x):
            assert batch[i, 0] == e.eval(r)[0]
            assert 0.0 <= batch[i, 0] <= 1.0


def _examples_dir():
    try:
        import fuzzylite
    except ImportError:
        return None
    if fuzzylite.__version__ != "8.0.6":
        return None
    return pathlib.Path(fuzzylite.__file__).parent / "examples"


def _points(e, seed, n=24):
    """Seeded points over each input's range, its ends included."""
    import fuzzylite  # noqa: F401  (only with pyfuzzylite)

    rng = np.random.default_rng(seed)
    lo = np.array([v.minimum for v in e.input_variables])
    hi = np.array([v.maximum for v in e.input_variables])
    return np.vstack([lo, hi, lo + rng.random((n, len(lo))) * (hi - lo)])


def test_every_example_engine_of_pyfuzzylite_gives_its_values():
    d = _examples_dir()
    if d is None:
        pytest.skip("pyfuzzylite 8.0.6 is not installed (pip install pyfuzzylite==8.0.6)")
    import fuzzylite as fl

    files = sorted(d.rglob("*.fll"))
    assert len(files) == 61
    worst = 0.0
    for k, f in enumerate(files):
        text = f.read_text()
        theirs = fl.FllImporter().from_string(text)
        ours = Engine.from_fll_file(f)
        assert ours.input_names == [v.name for v in theirs.input_variables], f.name
        x = _points(theirs, k)
        mine = ours.eval(x)
        for i, row in enumerate(x):
            for v, xi in zip(theirs.input_variables, row):
                v.value = float(xi)
            theirs.process()
            for j, o in enumerate(theirs.output_variables):
                want = float(np.ravel(o.value)[0])
                got = mine[i, j]
                if math.isnan(want):
                    assert math.isnan(got), f"{f.name} at {row}: {got}, pyfuzzylite nan"
                    continue
                tol = 1e-6 * max(1.0, abs(want))
                assert got == want or abs(got - want) <= tol, f"{f.name} at {row}: {got}, pyfuzzylite {want}"
                if math.isfinite(want):
                    worst = max(worst, abs(got - want))
    print(f"61 engines, worst difference {worst:.2e}")
