"""Benchmark: tightness and cost of the certified finite-burn envelope beside a worst-case search.

For each (scenario, gains): the envelope (bounds, sub-boxes evaluated, CPU time) and a
multi-start search over the actuator box with the batched simulator (corners, random
draws, then shrinking random refinements around the four worst; sampled evidence).
Tightness = certified bound / searched worst (>= 1 when sound). CPU times are
inflated on a loaded machine; compare ratios within one run.

    PYTHONPATH=. python benchmarks/bench_envelope.py [--boxes 160] [--quick]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # CPU time, not spinning BLAS threads

import numpy as np

from robustyaw.model.scenario import Scenario
from robustyaw.sim.integrate import simulate_batch
from robustyaw.timevarying import burn_envelope


def _figures(sc, gains, members, dt):
    b = simulate_batch(gains[0], gains[1], members[:, 0], members[:, 1], members[:, 2],
                       vehicle=sc.vehicle, t0=sc.t[0], t_final=sc.t[1], dt=dt, store_every=1)
    return np.stack([np.abs(b.x[:, 4]).max(axis=1), np.abs(b.x[:, 5]).max(axis=1),
                     np.abs(b.x[:, 2, -1])], axis=1)


def search(sc: Scenario, gains, n_random=64, rounds=4, seed=0, dt=1e-4):
    """Worst member per figure (peak |delta|, peak |delta'|, |psi(t1)|): sampled evidence."""
    rng = np.random.default_rng(seed)
    box = np.array(sc.actuator_box)
    lo, hi = box[:, 0], box[:, 1]
    corners = np.array(np.meshgrid(*box, indexing="ij")).reshape(3, -1).T
    pts = np.concatenate([corners, lo + rng.random((n_random, 3)) * (hi - lo)])
    vals = _figures(sc, gains, pts, dt)
    scale = 0.25
    for _ in range(rounds):
        seeds = np.unique(np.concatenate([np.argsort(-vals[:, k])[:4] for k in range(3)]))
        new = (pts[seeds][:, None, :] + scale * (hi - lo) * rng.standard_normal((len(seeds), 6, 3)))
        new = np.clip(new.reshape(-1, 3), lo, hi)
        pts = np.concatenate([pts, new])
        vals = np.concatenate([vals, _figures(sc, gains, new, dt)])
        scale *= 0.5
    return vals.max(axis=0), len(pts)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--boxes", type=int, default=160)
    ap.add_argument("--quick", action="store_true", help="one gain pair per scenario")
    args = ap.parse_args(argv)
    paper = Scenario.paper()
    other = Scenario.from_toml("examples/scenarios/other_vehicle.toml")
    cases = [("paper", paper, (0.9428, 0.2253)), ("other_vehicle", other, (1.645, 0.2623))]
    if not args.quick:
        cases += [("paper", paper, (0.81, 0.38)), ("paper", paper, (1.33, 0.2)),
                  ("paper [0.4, 0.6] s", Scenario.from_dict({**paper.to_dict(), "t": [0.4, 0.6]}),
                   (0.9428, 0.2253))]
    print(f"{'case':22s} {'gains':18s} {'bound/searched worst (delta, rate, psi)':42s} "
          f"{'boxes':>6s} {'env CPU s':>9s} {'search runs':>11s} {'search CPU s':>12s}")
    for name, sc, gains in cases:
        t = time.process_time()
        env = burn_envelope(sc, gains, max_boxes=args.boxes)
        t_env = time.process_time() - t
        t = time.process_time()
        worst, runs = search(sc, gains)
        t_search = time.process_time() - t
        b = np.array([env.delta_peak_rad, env.delta_rate_peak_rad_s, env.psi_t1_rad])
        ratio = b / worst
        assert np.all(ratio >= 1.0 - 1e-4), "envelope below a simulated member"
        print(f"{name:22s} {str(gains):18s} "
              f"{'  '.join(f'{r:6.3f}' for r in ratio):42s} {env.work['evaluated']:6d} "
              f"{t_env:9.2f} {runs:11d} {t_search:12.2f}")
        print(f"{'':22s} bounds {np.round(b, 5).tolist()} vs searched "
              f"{np.round(worst, 5).tolist()}", flush=True)


if __name__ == "__main__":
    main()
