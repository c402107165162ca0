"""Margins over the box, re-checked against python-control on single members."""

import control
import numpy as np
import pytest

from robustyaw import ModelError, Scenario
from robustyaw.design.margins import (
    box_margins,
    disk_margin_figures,
    loop_response,
    loop_transfer_function,
)


@pytest.fixture(scope="module")
def paper_margins():
    return box_margins(Scenario.paper(), 1.33, 0.2, n_grid=3, n_times=5)


def test_loop_response_is_the_characteristic_equation():
    # 1 + L(s) = 0 exactly at the closed-loop roots s^2 D(s) - a (Kp + Kd s) = 0
    from robustyaw.family.frozen import characteristic_coefficients

    p0, p1, p2 = characteristic_coefficients(0.004, 0.02, 0.3, -1.7)
    r = np.roots(p0 + 1.33 * p1 + 0.2 * p2)
    # evaluate L at complex s through the TF (loop_response takes real omega: s = j omega)
    L = loop_transfer_function(0.004, 0.02, 0.3, -1.7, 1.33, 0.2)
    assert np.allclose(1 + L(r), 0, atol=1e-8)
    w = np.array([0.3, 3.0, 30.0])
    assert np.allclose(loop_response(0.004, 0.02, 0.3, -1.7, 1.33, 0.2, w), L(1j * w))


@pytest.mark.parametrize("i", [0, 7, 40, -1])
def test_classical_margins_match_python_control(paper_margins, i):
    m = paper_margins
    t1, t2, z, _, a = m.members[i]
    gm, pm, _, wpc, wgc, _ = control.stability_margins(
        loop_transfer_function(t1, t2, z, a, m.kp, m.kd), returnall=True)
    gm, pm, wgc = np.atleast_1d(gm), np.atleast_1d(pm), np.atleast_1d(wgc)
    up = gm[gm > 1]
    assert m.values["gm_upper"][i] == pytest.approx(up.min(), rel=1e-7)
    assert m.values["pm"][i] == pytest.approx(pm.min(), rel=1e-7)
    assert m.values["wgc"][i] == pytest.approx(wgc[np.argmin(pm)], rel=1e-7)


def test_delay_margin_puts_the_nyquist_curve_on_minus_one(paper_margins):
    m = paper_margins
    _, who = m.worst("delay")
    i = int(np.argmin(m.values["delay"]))
    w, dm = m.values["wgc"][i], m.values["delay"][i]
    t1, t2, z, _, a = m.members[i]
    L = loop_response(t1, t2, z, a, m.kp, m.kd, [w])[0]
    assert L * np.exp(-1j * w * dm) == pytest.approx(-1.0, abs=1e-6)
    assert who["tau1"] == t1


@pytest.mark.parametrize("skew", [-1.0, -0.5, 0.0, 0.5, 1.0])
def test_disk_margin_matches_python_control(skew):
    sc = Scenario.paper()
    m = box_margins(sc, 1.33, 0.2, n_grid=2, n_times=2, skew=skew, n_omega=2000)
    for i in (0, 5):
        t1, t2, z, _, a = m.members[i]
        L = loop_transfer_function(t1, t2, z, a, 1.33, 0.2)
        dm, dgm, dpm = control.disk_margins(L, m.omega, skew=skew)
        # the refined peak can only be higher than the grid's: alpha <= python-control's
        assert m.values["disk_alpha"][i] <= dm * (1 + 1e-12)
        assert m.values["disk_alpha"][i] == pytest.approx(dm, rel=2e-3)
        # and python-control on a fine grid around our peak frequency agrees closely
        fine = np.linspace(0.9, 1.1, 4001) * m.omega[np.argmin(np.abs(
            1 / (1 + loop_response(t1, t2, z, a, 1.33, 0.2, m.omega)) + (skew - 1) / 2) ** -1)]
        dm_fine, dgm_fine, dpm_fine = control.disk_margins(L, fine, skew=skew)
        assert m.values["disk_alpha"][i] == pytest.approx(dm_fine, rel=1e-6)
        gm_, pm_ = disk_margin_figures(dm_fine, skew)
        assert gm_ == pytest.approx(dgm_fine, rel=1e-9)
        assert pm_ == pytest.approx(dpm_fine, rel=1e-9)


def test_disk_margin_figures_textbook_values():
    # Seiler, Packard & Gahinet (2020): balanced disk alpha gives gain range
    # [(2 - alpha)/(2 + alpha), (2 + alpha)/(2 - alpha)] and phase 2 atan(alpha / 2).
    for alpha in (0.2, 0.75, 1.5):
        gm, pm = disk_margin_figures(alpha)
        assert gm == pytest.approx(20 * np.log10((2 + alpha) / (2 - alpha)))
        assert pm == pytest.approx(np.degrees(2 * np.arctan(alpha / 2)))
    gm, pm = disk_margin_figures(2.0)       # L = k/s: |S - 1/2| = 1/2, alpha = 2
    assert np.isinf(gm) and pm == 90.0


def test_worst_member_is_named_and_margins_positive(paper_margins):
    m = paper_margins
    assert m.stable.all()
    for name in ("gm_upper", "pm", "delay", "disk_alpha"):
        v, who = m.worst(name)
        assert v > 0 and set(who) == {"tau1", "tau2", "zeta", "t", "a"}
        assert v == m.values[name].min()
    d = m.to_dict()
    assert d["worst"]["pm"]["value"] == pytest.approx(m.values["pm"].min())
    assert "sampled" in d["kind"] and "worst phase margin" in m.summary()


def test_unstable_members_get_zero_margins():
    # Kp = 60 with little Kd leaves the certified region (paper region: Kp up to ~50)
    m = box_margins(Scenario.paper(), 60.0, 0.05, n_grid=2, n_times=3)
    assert not m.stable.all()
    assert m.worst("disk_alpha")[0] == 0.0 and m.worst("pm")[0] == 0.0


def test_non_paper_scenario_margins():
    sc = Scenario(tau1=(0.002, 0.02), tau2=(0.01, 0.04), zeta=(0.2, 0.6), t=(0.35, 0.65),
                  a_rel_error=0.1)
    m = box_margins(sc, 1.0, 0.3, n_grid=3, n_times=4)
    assert m.members[:, 4].min() == pytest.approx(sc.a_range[0])
    assert m.members[:, 4].max() == pytest.approx(sc.a_range[1])
    assert np.isfinite(m.worst("pm")[0]) and m.worst("pm")[0] > 0


def test_bad_skew_and_grid_are_named():
    with pytest.raises(ModelError, match="skew"):
        box_margins(Scenario.paper(), 1.33, 0.2, skew=2.0)
    with pytest.raises(ModelError, match="omega"):
        box_margins(Scenario.paper(), 1.33, 0.2, omega=[1.0, 0.5, 2.0])


def test_plot_returns_axes(paper_margins):
    import matplotlib

    matplotlib.use("Agg")
    ax = paper_margins.plot()
    assert ax.get_xlabel() == "Re L(jw)"
