"""Sweep results: one type per study kind, each with ``summary()``, ``plot()``, ``to_dict()``.

Built from a sweep directory by :func:`load_sweep` (the table holds only finished
tasks, so a partial sweep can be inspected; ``complete`` says whether it is).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from robustyaw.sweep.store import PROVENANCE_COLUMNS, SweepError, SweepStore
from robustyaw.sweep.study import Study, StudyKind
from robustyaw.sweep.tasks import gain_cells, plan_tasks

__all__ = ["ToleranceMap", "ScenarioSweep", "MonteCarloSweep", "load_sweep", "save_outputs"]


def _clean(x: float) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _marks(ax, marks) -> None:
    for k, (label, kp, kd) in enumerate(marks):
        ax.plot(kp, kd, marker="**Pd^"[k % 5], color="red" if k == 0 else f"C{k + 3}",
                ms=11, ls="none", mec="k", mew=0.5, label=label)


@dataclass(frozen=True, eq=False)
class _Sweep:
    study: Study
    table: pa.Table
    n_tasks: int
    n_finished: int

    @property
    def complete(self) -> bool:
        """True when every task of the study is in the table."""
        return self.n_finished == self.n_tasks

    @property
    def results(self) -> pa.Table:
        """The table without provenance columns (what is compared between runs)."""
        return self.table.drop_columns([c for c in PROVENANCE_COLUMNS
                                        if c in self.table.column_names])

    def col(self, name: str) -> np.ndarray:
        """One column as a numpy array."""
        return self.table.column(name).to_numpy(zero_copy_only=False)

    def _head(self) -> dict[str, Any]:
        return {"kind": self.study.kind.value, "study": self.study.name,
                "study_digest": self.study.digest(), "scenario": self.study.scenario.name,
                "n_tasks": self.n_tasks, "n_finished": self.n_finished,
                "complete": self.complete,
                "marks": [{"label": m[0], "kp": m[1], "kd": m[2]} for m in self.study.marks]}


@dataclass(frozen=True, eq=False)
class ToleranceMap(_Sweep):
    """Per gain cell, the largest certified scaling ``s`` of the actuator box.

    ``s_certified[i, j]`` (Kp index i, Kd index j) is a **proof**: the cell is certified
    robustly stable for ``centre +- s halfwidth`` of tau1, tau2, zeta and the whole burn
    window; NaN where even the nominal actuator (``s = 0``) is not certified or the
    cell was not computed. ``s_failed`` is the smallest scaling tried above it whose
    certification failed (NaN when the cap passed): not a proof of instability, the
    test is conservative. ``certified_at_box``: the scenario's box (``s = 1``) passed.
    """

    def _grid(self, name: str, fill) -> np.ndarray:
        nx, ny = self.study.spec.grid
        out = np.full(nx * ny, fill, dtype=float if isinstance(fill, float) else bool)
        if self.table.num_rows:
            out[self.col("cell")] = self.col(name)
        return out.reshape(nx, ny)

    @property
    def s_certified(self) -> np.ndarray:
        """(nx, ny) certified scaling (NaN: none)."""
        return self._grid("s_certified", np.nan)

    @property
    def s_failed(self) -> np.ndarray:
        """(nx, ny) smallest failing scaling tried (NaN: the cap passed)."""
        return self._grid("s_failed", np.nan)

    @property
    def certified_at_box(self) -> np.ndarray:
        """(nx, ny) True where the scenario's own box is certified."""
        return self._grid("certified_at_box", False)

    @property
    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell edges along Kp and Kd."""
        c = gain_cells(self.study.scenario, self.study.spec)
        nx, ny = self.study.spec.grid
        c = c.reshape(nx, ny, 4)
        return np.r_[c[:, 0, 0], c[-1, 0, 1]], np.r_[c[0, :, 2], c[0, -1, 3]]

    @property
    def s_cap(self) -> float:
        """The largest scaling tried (``s_max`` capped physically)."""
        return float(self.col("s_cap")[0]) if self.table.num_rows else float("nan")

    def tolerance_at(self, kp: float, kd: float) -> float:
        """``s_certified`` of the cell containing ``(kp, kd)`` (NaN outside the window)."""
        ek, ed = self.edges
        i = np.searchsorted(ek, kp, side="right") - 1
        j = np.searchsorted(ed, kd, side="right") - 1
        if not (0 <= i < ek.size - 1 and 0 <= j < ed.size - 1):
            return float("nan")
        return float(self.s_certified[i, j])

    def outline(self) -> list[np.ndarray]:
        """Exterior rings of the union of cells certified at the scenario's box."""
        import shapely

        c = gain_cells(self.study.scenario, self.study.spec)[self.certified_at_box.ravel()]
        if not c.size:
            return []
        u = shapely.union_all(shapely.box(c[:, 0], c[:, 2], c[:, 1], c[:, 3]))
        return [np.asarray(g.exterior.coords) for g in shapely.get_parts(u) if not g.is_empty]

    def area(self, s: float = 1.0) -> float:
        """Gain-plane area of the cells certified at scaling ``s`` or more."""
        ek, ed = self.edges
        cell_area = np.diff(ek)[:, None] * np.diff(ed)[None, :]
        return float(np.sum(cell_area[np.nan_to_num(self.s_certified, nan=-1.0) >= s]))

    def summary(self) -> str:
        """A short account (proof for s_certified; the bracket above it is not)."""
        s = self.s_certified
        nx, ny = self.study.spec.grid
        ok = np.isfinite(s)
        lines = [f"Tolerance map {self.study.name!r} on {self.study.scenario.name!r}: "
                 f"{nx} x {ny} cells, box scaling s in [0, {self.s_cap:.4g}] to "
                 f"{self.study.spec.tol:g} ({self.n_finished}/{self.n_tasks} tasks)",
                 f"  certified (proof) at s = 0 (nominal actuator): {int(ok.sum())} cells; "
                 f"at s = 1 (the scenario's box): {int(self.certified_at_box.sum())} cells, "
                 f"area {self.area(1.0):.4g}; at the cap: "
                 f"{int(np.sum(ok & np.isnan(self.s_failed)))} cells"]
        if ok.any():
            lines.append(f"  s over certified cells: median {np.median(s[ok]):.3g}, max "
                         f"{s[ok].max():.3g}")
        ek, ed = self.edges
        for label, kp, kd in self.study.marks:
            note = ""
            i = np.searchsorted(ek, kp, side="right") - 1
            j = np.searchsorted(ed, kd, side="right") - 1
            if (0 <= i < ek.size - 1 and 0 <= j < ed.size - 1) and min(ek[i], ed[j]) <= 0:
                note = (" (its cell touches Kp = 0 or Kd = 0, where a closed-loop pole sits "
                        "at the origin: never certifiable; start the window above 0)")
            lines.append(f"  {label}: s = {self.tolerance_at(kp, kd):.3g}{note}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (NaN as null)."""
        ek, ed = self.edges
        grid = lambda a: [[_clean(x) for x in row] for row in a]  # noqa: E731
        return {**self._head(), "provenance": "certified (proof): s_certified; s_failed is "
                "the smallest scaling whose certification failed (not a proof)",
                "grid": list(self.study.spec.grid), "kp_edges": ek.tolist(),
                "kd_edges": ed.tolist(), "s_cap": _clean(self.s_cap),
                "tol": self.study.spec.tol, "s_certified": grid(self.s_certified),
                "s_failed": grid(self.s_failed),
                "certified_at_box": self.certified_at_box.tolist(),
                "area_at_box": self.area(1.0),
                "outline": [p.tolist() for p in self.outline()],
                "at_marks": {m[0]: _clean(self.tolerance_at(m[1], m[2]))
                             for m in self.study.marks}}

    def plot(self, ax=None, *, marks=None):
        """Heat map of ``s_certified`` over (Kp, Kd), the s = 1 outline, marks; the Axes.

        ``marks``: ``(label, kp, kd)`` triples to draw instead of the study's (e.g. the
        paper's and the recommended gains).
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.5))
        ek, ed = self.edges
        s = np.ma.masked_invalid(self.s_certified)
        ax.set_facecolor("0.85")
        mesh = ax.pcolormesh(ek, ed, s.T, cmap="viridis", vmin=0.0,
                             vmax=self.s_cap if math.isfinite(self.s_cap) else None,
                             shading="flat")
        ax.figure.colorbar(mesh, ax=ax, label="certified box scaling s (1 = scenario box)")
        for k, ring in enumerate(self.outline()):
            ax.plot(ring[:, 0], ring[:, 1], color="w", lw=1.6,
                    label="certified at the scenario's box (s = 1)" if k == 0 else None)
        _marks(ax, self.study.marks if marks is None else marks)
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd (s)")
        ax.set_title("Actuator-box tolerance per gain cell (proof; grey: not certified "
                     "at s = 0)", fontsize=9)
        ax.legend(loc="upper right", fontsize=7)
        return ax


@dataclass(frozen=True, eq=False)
class ScenarioSweep(_Sweep):
    """Sampled (evidence) and certified (proof) region per scenario of the sweep."""

    def rows(self) -> list[dict[str, Any]]:
        """One dict per finished scenario, in scenario order (polygons decoded)."""
        out = []
        for r in self.results.to_pylist():
            r = dict(r)
            for k in ("sampled_polygons", "certified_polygons", "overrides", "scenario"):
                r[k] = json.loads(r[k])
            out.append(r)
        return sorted(out, key=lambda r: r["index"])

    def summary(self) -> str:
        """One line per scenario."""
        lines = [f"Scenario sweep {self.study.name!r}: {self.n_finished}/{self.n_tasks} "
                 "scenarios (sampled = evidence, certified = proof)"]
        for r in self.rows():
            lines.append(f"  [{r['index']}] {r['name']}: sampled area {r['sampled_area']:.4g} "
                         f"(Kp <= {r['sampled_max_kp']:.4g}, Kd <= {r['sampled_max_kd']:.4g}), "
                         f"certified {r['certified_area']:.4g} "
                         f"({100 * r['conservatism']:.1f} %), paper gains certified "
                         f"{r['paper_gains_certified']}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        rows = [{k: (_clean(v) if isinstance(v, float) else v) for k, v in r.items()}
                for r in self.rows()]
        return {**self._head(), "provenance": "sampled: evidence, not proof; certified: proof",
                "scenarios": rows}

    def plot(self, ax=None, *, marks=None):
        """Overlay of the certified regions' outlines (one colour per scenario); the Axes.

        ``marks``: ``(label, kp, kd)`` triples to draw instead of the study's.
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.5))
        for r in self.rows():
            c = f"C{r['index'] % 10}"
            for k, ring in enumerate(r["certified_polygons"]):
                ring = np.asarray(ring)
                ax.plot(ring[:, 0], ring[:, 1], color=c, lw=1.4,
                        label=f"{r['name']} (certified)" if k == 0 else None)
            for ring in r["sampled_polygons"]:
                ring = np.asarray(ring)
                ax.plot(ring[:, 0], ring[:, 1], color=c, lw=0.8, ls="--")
        _marks(ax, self.study.marks if marks is None else marks)
        ax.set_xlabel("Kp")
        ax.set_ylabel("Kd (s)")
        ax.set_title("Certified regions (solid, proof) and sampled (dashed, evidence)",
                     fontsize=9)
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        return ax

    def plot_multiples(self, fig=None, *, marks=None):
        """Small multiples: sampled (blue) and certified (green) region per scenario."""
        import matplotlib.pyplot as plt

        rows = self.rows()
        n = max(1, len(rows))
        ncol = min(n, 3)
        nrow = -(-n // ncol)
        if fig is None:
            fig = plt.figure(figsize=(3.4 * ncol, 2.8 * nrow))
        axes = np.atleast_1d(fig.subplots(nrow, ncol, sharex=True, sharey=True)).ravel()
        for ax, r in zip(axes, rows, strict=False):
            for ring in r["sampled_polygons"]:
                ring = np.asarray(ring)
                ax.fill(ring[:, 0], ring[:, 1], color="tab:blue", alpha=0.2)
            for ring in r["certified_polygons"]:
                ring = np.asarray(ring)
                ax.fill(ring[:, 0], ring[:, 1], color="tab:green", alpha=0.6)
            _marks(ax, self.study.marks if marks is None else marks)
            ax.set_title(r["name"], fontsize=7)
        for ax in axes[len(rows):]:
            ax.set_visible(False)
        fig.supxlabel("Kp")
        fig.supylabel("Kd (s)")
        fig.tight_layout()
        return fig


@dataclass(frozen=True, eq=False)
class MonteCarloSweep(_Sweep):
    """Time-varying runs per gain pair, aggregated over chunks (sampled evidence)."""

    def per_gain(self) -> list[dict[str, Any]]:
        """Totals per gain pair: runs, share within the engine limit, worst run."""
        out = []
        if not self.table.num_rows:
            return out
        g, n, ok = self.col("gain"), self.col("n_runs"), self.col("n_within_limit")
        dmax = self.col("delta_abs_max")
        for k, (kp, kd) in enumerate(self.study.spec.gains):
            sel = np.flatnonzero(g == k)
            if not sel.size:
                continue
            w = sel[np.argmax(dmax[sel])]
            runs, within = int(n[sel].sum()), int(ok[sel].sum())
            out.append({"kp": kp, "kd": kd, "n_runs": runs, "n_within_limit": within,
                        "fraction_within_limit": within / runs,
                        "delta_abs_max": float(dmax[w]),
                        "delta_limit": float(self.col("delta_limit")[w]),
                        "worst_params": {k2: float(self.col(f"worst_{k2}")[w])
                                         for k2 in ("tau1", "tau2", "zeta")}})
        return out

    def summary(self) -> str:
        """One line per gain pair."""
        lines = [f"Monte Carlo sweep {self.study.name!r} (sampled evidence, box corners in "
                 f"the first chunk): {self.n_finished}/{self.n_tasks} chunks"]
        for r in self.per_gain():
            lines.append(f"  Kp={r['kp']:.4g}, Kd={r['kd']:.4g}: {r['n_runs']} runs, "
                         f"{100 * r['fraction_within_limit']:.2f} % within the engine limit, "
                         f"max|delta| {r['delta_abs_max']:.4f} rad (limit "
                         f"{r['delta_limit']:.4f}) at {r['worst_params']}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {**self._head(), "provenance": "sampled evidence (time-varying simulation)",
                "seed": self.study.spec.seed, "gains": self.per_gain()}

    def plot(self, ax=None):
        """Histogram of max|delta| per run, per gain pair, with the engine limit; the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4))
        g = self.col("gain") if self.table.num_rows else np.zeros(0)
        per_run = self.table.column("delta_abs_max_per_run").to_pylist() \
            if self.table.num_rows else []
        for k, (kp, kd) in enumerate(self.study.spec.gains):
            vals = np.concatenate([per_run[i] for i in np.flatnonzero(g == k)] or [[]])
            if vals.size:
                ax.hist(vals, bins=60, alpha=0.5, label=f"Kp={kp:.3g}, Kd={kd:.3g}")
        if self.table.num_rows:
            ax.axvline(float(self.col("delta_limit")[0]), color="C3", ls="--",
                       label="engine limit")
        ax.set_xlabel("max |delta| per run (rad)")
        ax.set_ylabel("runs")
        ax.set_title("Monte Carlo over the actuator box (sampled evidence)", fontsize=9)
        ax.legend(fontsize=7)
        return ax


_TYPES = {StudyKind.TOLERANCE_MAP: ToleranceMap, StudyKind.SCENARIOS: ScenarioSweep,
          StudyKind.MONTE_CARLO: MonteCarloSweep}


def load_sweep(out: str | Path) -> ToleranceMap | ScenarioSweep | MonteCarloSweep:
    """The result stored in a sweep directory (finished tasks only)."""
    store = SweepStore(Path(out))
    if not store.exists():
        raise SweepError(f"`out` {str(out)!r} holds no sweep (no study.json)")
    study = store.study()
    table = store.read()
    n_tasks = len(plan_tasks(study))
    return _TYPES[study.kind](study, table, n_tasks, len(store.finished()))


def save_outputs(result, out: str | Path) -> list[Path]:
    """Write ``sweep.png`` (the figure) and ``summary.json`` (``to_dict()``) into ``out``."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    out = Path(out)
    ax = result.plot()
    png = out / "sweep.png"
    ax.figure.savefig(png, dpi=130, bbox_inches="tight")
    plt.close(ax.figure)
    js = out / "summary.json"
    js.write_text(json.dumps(result.to_dict(), indent=1, allow_nan=False), encoding="utf-8")
    return [png, js]
