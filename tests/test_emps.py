"""The EMPS benchmark's published IDIM-LS model, reproduced from the shipped estimation set by the
benchmark's own protocol (Janot, Gautier & Brunot 2019)."""
import numpy as np
import pytest
from scipy import signal

import frictionlab as fl
from frictionlab import emps


@pytest.fixture(scope="module")
def data():
    return emps.load()


def test_the_shipped_record_is_the_benchmark_estimation_set(data):
    assert len(data.t) == 24841 and data.x_ref is not None
    # the recording clock jitters by a few 1e-8 s around 1 ms; the period is the mean step
    assert 1e-8 < np.max(np.abs(np.diff(data.t) - 1e-3)) < 1e-7
    assert data.sample_period_s == pytest.approx(1e-3, rel=1e-12)
    # the encoder's quantum: 5e-8 m
    steps = np.abs(np.diff(data.x))
    assert np.min(steps[steps > 0]) == pytest.approx(5e-8, rel=1e-6)


@pytest.mark.parametrize("asymmetric", [False, True])
def test_the_published_idim_ls_model_is_reproduced_to_its_digits(data, asymmetric):
    fit = emps.idim_ls(data, asymmetric=asymmetric)
    published = emps.PUBLISHED_ASYMMETRIC if asymmetric else emps.PUBLISHED
    for name, value in fit.parameters.items():
        # published to 4 decimals: each agrees to its last digit
        assert abs(value - published[name]) <= 1e-4 + 1e-6 * abs(value), (name, value, published[name])
    assert fit.relerr_percent == pytest.approx(published["relerr"], abs=1e-4)


def test_the_published_relative_standard_deviations(data):
    rel = emps.idim_ls(data).relative_std_percent()
    # published: M 0.11 %, F_v 0.56 %, F_c 0.50 %, offset 1.40 %
    for name, pub in (("M", 0.11), ("F_v", 0.56), ("F_c", 0.50), ("offset", 1.40)):
        assert rel[name] == pytest.approx(pub, abs=0.02), (name, rel[name])


def test_matlab_filtfilt_pads_as_matlab_does_not_as_scipys_default():
    b, a = signal.butter(4, 0.2)
    y = np.cumsum(np.random.default_rng(0).normal(size=200))
    ours = emps.matlab_filtfilt(b, a, y)
    # MATLAB: odd reflection over 3 (nfilt - 1) = 12 samples, written out here by hand
    ext = np.concatenate([2 * y[0] - y[12:0:-1], y, 2 * y[-1] - y[-2:-14:-1]])
    zi = signal.lfilter_zi(b, a)
    f, _ = signal.lfilter(b, a, ext, zi=zi * ext[0])
    r, _ = signal.lfilter(b, a, f[::-1], zi=zi * f[-1])
    assert np.allclose(ours, r[::-1][12:-12], rtol=0, atol=1e-12)
    assert not np.allclose(ours, signal.filtfilt(b, a, y), rtol=0, atol=1e-9)


def test_matlab_decimate_keeps_the_last_sample_aligned():
    y = np.arange(25.0)
    # n = 25, r = 10: MATLAB keeps samples 5, 15, 25 (1-based)
    out = emps.matlab_decimate(y, 10)
    assert len(out) == 3
    b, a = signal.cheby1(8, 0.05, 0.08)
    with pytest.raises(fl.InputError, match="the filter needs more than 24"):
        emps.matlab_decimate(y[:20], 10)
    assert np.allclose(out, emps.matlab_filtfilt(b, a, y)[4::10])


def test_diffcent_is_the_benchmarks_difference():
    y = np.array([0.0, 1.0, 4.0, 9.0])
    assert emps.diffcent(y, 0.5).tolist() == [2.0, 4.0, 8.0, 10.0]


def test_bad_records_are_named(data, tmp_path):
    t = data.t[:3000].copy()
    t[100] = t[99]
    with pytest.raises(fl.InputError, match=r"t must increase|it must increase"):
        emps.idim_ls(emps.EmpsData(t=t, x=data.x[:3000], u=data.u[:3000]))
    t = data.t[:3000] * 1.0
    t[100] += 5e-6       # 0.5 % of the step: beyond a clock's jitter
    with pytest.raises(fl.InputError, match="not uniformly sampled"):
        emps.idim_ls(emps.EmpsData(t=t, x=data.x[:3000], u=data.u[:3000]))
    x = data.x[:3000].copy()
    x[7] = np.nan
    with pytest.raises(fl.InputError, match=r"invalid x\[7\] = nan"):
        emps.EmpsData(t=data.t[:3000], x=x, u=data.u[:3000])
    with pytest.raises(fl.InputError, match="never changes"):
        emps.idim_ls(emps.EmpsData(t=data.t[:3000], x=np.zeros(3000), u=data.u[:3000]))
    with pytest.raises(fl.InputError, match="too few"):
        emps.idim_ls(emps.EmpsData(t=data.t[:200], x=data.x[:200], u=data.u[:200]))
    with pytest.raises(fl.InputError, match="does not excite every parameter"):
        emps.idim_ls(emps.EmpsData(t=data.t[:400], x=data.x[:400], u=data.u[:400]), asymmetric=True)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,0\n0.001,0\n")
    with pytest.raises(fl.InputError, match="missing column 'u'"):
        emps.load(bad)
