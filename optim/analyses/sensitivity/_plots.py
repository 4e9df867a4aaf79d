"""Figures of the sensitivity stage (PNG bytes): tornado, one-at-a-time bars, Sobol bars."""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from optim.reporting._figures import figure
from optim.reporting._plots import COLOURS, plt, to_png

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from optim.analyses.sensitivity._stage import LocalElasticities, OneAtATime, SobolIndices


def _heat(ax: Axes, M: ArrayLike, rows: Sequence[str], cols: Sequence[str], label: str, cmap: str = "RdBu_r", symmetric: bool = True,
          fmt: str = "{:+.2f}") -> None:
    M = np.asarray(M, float)
    finite = M[np.isfinite(M)]
    vmax = float(np.max(np.abs(finite))) if finite.size else 1.0
    vmax = vmax or 1.0
    M = np.where(np.abs(M) < 1e-9 * vmax, 0.0, M)  # no "-0.00" from round-off
    im = ax.imshow(M, cmap=cmap, vmin=-vmax if symmetric else 0, vmax=vmax, aspect="auto")
    ax.set_xticks(range(len(cols)), cols, rotation=30, ha="right", fontsize=8)
    ax.set_yticks(range(len(rows)), rows, fontsize=8)
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            if np.isfinite(M[i, j]):
                strong = abs(M[i, j]) > 0.6 * vmax
                ax.text(j, i, fmt.format(M[i, j]), ha="center", va="center", fontsize=7,
                        color=("white" if strong else "black") if symmetric else ("black" if strong else "white"))
    cb = plt.colorbar(im, ax=ax, fraction=0.05, pad=0.02)
    cb.set_label(label, fontsize=8)


def _axle_cols(outputs: Sequence[str]) -> list[str]:
    return [o.split("[", 1)[-1].removesuffix("]") for o in outputs]  # wear[axle], friction_work[axle], ...


@figure
def tornado(local: LocalElasticities, title: str) -> bytes:
    """``local``: ``optim.analyses.sensitivity._stage.LocalElasticities``. Elasticities [% per %]: objective as sorted horizontal bars; per-axle wear changes as a share of the objective."""
    labels = local.parameters
    e = np.array([np.nan if v is None else v for v in local.elasticity["objective"]], float)
    keep = [k for k in range(len(labels)) if np.isfinite(e[k])]
    order = sorted(keep, key=lambda k: abs(e[k]))  # largest at the top
    wear = [o for o in local.outputs if o != "objective"]
    # each axle's wear change as a share of the objective (p dW_i/dp / f [% per %]): an axle whose wear is
    # negligible shows a negligible entry, however large its own relative change
    q0, f0 = np.asarray(local.nominal, float), float(local.value[0])
    W = np.array([[q0[k] * local.derivative[o][k] / f0 if f0 else np.nan for o in wear] for k in order[::-1]])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 0.32 * len(order) + 1.8), gridspec_kw={"width_ratios": [1.1, 1]})
    y = np.arange(len(order))
    a1.barh(y, e[order], color=[COLOURS[3] if e[k] > 0 else COLOURS[0] for k in order])
    a1.set_yticks(y, [labels[k] for k in order], fontsize=8)
    for yi, k in zip(y, order):
        a1.text(e[k], yi, f" {e[k]:+.3f} ", va="center", ha="left" if e[k] >= 0 else "right", fontsize=7)
    a1.axvline(0, color="k", lw=0.8)
    lim = max(np.max(np.abs(e[keep])) if keep else 1.0, 1e-12) * 1.35
    a1.set_xlim(-lim, lim)
    a1.set_xlabel("elasticity of the objective d ln f / d ln p [% per %]")
    a1.set_title("objective", fontsize=10)
    a1.grid(True, axis="x", alpha=0.3)
    _heat(a2, W, [labels[k] for k in order[::-1]], _axle_cols(wear), "p dW_i/dp / f [% of the objective per %]")
    a2.set_xlabel("axle (speed-weighted wear)")
    a2.set_title("wear of each axle, as a share of the objective", fontsize=10)
    fig.suptitle(title, fontsize=11)
    omitted = [labels[k] for k in range(len(labels)) if k not in keep]
    if omitted:
        fig.text(0.01, 0.0, "no elasticity (0 in the study): " + ", ".join(omitted), fontsize=8, va="bottom")
    return to_png(fig, rect=(0, 0.03, 1, 1) if omitted else None)  # a rect costs the layout a second pass


@figure
def one_at_a_time(oat: OneAtATime, title: str) -> bytes:
    """Objective change [%] for each parameter moved by each percentage (grouped horizontal bars)."""
    labels = oat.parameters
    C = np.array(oat.change_percent["objective"], float)  # n_params x n_percents
    order = sorted(range(len(labels)), key=lambda k: np.max(np.abs(C[k])))
    fig, ax = plt.subplots(figsize=(8, 0.42 * len(labels) + 1.6))
    n = len(oat.percents)
    h = 0.8 / n
    for j, pct in enumerate(oat.percents):
        ax.barh(np.arange(len(order)) - 0.4 + h * (j + 0.5), C[order, j], height=h,
                color=plt.cm.coolwarm(j / max(n - 1, 1)), label=f"parameter {pct:+g} %")
    ax.set_yticks(range(len(order)), [labels[k] for k in order], fontsize=8)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("change of the objective [%]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return to_png(fig)


@figure
def sobol(sob: SobolIndices, title: str) -> bytes:
    """Sobol indices [-]: objective S1 and ST with confidence intervals, per-axle ST as a heat map."""
    labels = sob.parameters
    ind = sob.indices
    o = ind["objective"]
    S1, S1c, ST, STc = (np.array(getattr(o, k), float) for k in ("S1", "S1_conf", "ST", "ST_conf"))
    order = sorted(range(len(labels)), key=lambda k: ST[k])
    wear = [k for k in ind if k != "objective"]
    W = np.array([[ind[w].ST[k] for w in wear] for k in order[::-1]])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 0.32 * len(labels) + 1.8), gridspec_kw={"width_ratios": [1.1, 1]})
    y = np.arange(len(order))
    a1.barh(y + 0.2, ST[order], 0.4, xerr=STc[order], color=COLOURS[1], capsize=2, label="total ST")
    a1.barh(y - 0.2, S1[order], 0.4, xerr=S1c[order], color=COLOURS[0], capsize=2, label="first order S1")
    a1.set_yticks(y, [labels[k] for k in order], fontsize=8)
    a1.axvline(0, color="k", lw=0.8)
    a1.set_xlabel(f"Sobol index of the objective [-] (bars: {100 * sob.conf_level:g} % CI)")
    a1.set_title("objective", fontsize=10)
    a1.grid(True, axis="x", alpha=0.3)
    a1.legend(fontsize=8, loc="lower right")
    _heat(a2, W, [labels[k] for k in order[::-1]], _axle_cols(wear), "total index ST [-]", cmap="viridis",
          symmetric=False, fmt="{:.2f}")
    a2.set_xlabel("axle (speed-weighted wear)")
    a2.set_title("wear of each axle: ST", fontsize=10)
    fig.suptitle(title, fontsize=11)
    return to_png(fig)
