"""The Monte Carlo report's figures (edl_bench.mc_report): Table 3 histograms with the
paper's values, convergence with the number of cases, touchdown velocities against the
requirement box, the landing footprint with its dispersion ellipse. Each returns (caption,
file name) for the page."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from edl_bench.mc_stats import HIGH_P, LOW_P, ellipse, finite, num  # noqa: E402
from edl_bench.metrics import PAPER_TABLE3, TABLE3_LABELS  # noqa: E402

DPI = 100


def histograms(rep: Path, c: dict, t3: dict) -> tuple[str, str]:
    keys = list(TABLE3_LABELS)
    fig, axs = plt.subplots(4, 3, figsize=(11, 11))
    for ax, key in zip(axs.ravel(), keys, strict=False):
        x = finite(num(c, key))
        if len(x):
            ax.hist(x, bins=max(5, min(40, len(x) // 5)), color="0.6")
        p = PAPER_TABLE3[key]
        for v, ls in zip(p, (":", "-", ":"), strict=True):
            ax.axvline(v, color="C3", ls=ls, lw=1.2)
        s = t3[key]
        for v, ls in ((s["low"], ":"), (s["mean"], "-"), (s["high"], ":")):
            if math.isfinite(v):
                ax.axvline(v, color="C0", ls=ls, lw=1.0)
        ax.set_title(TABLE3_LABELS[key], fontsize=7)
        ax.tick_params(labelsize=7)
    for ax in axs.ravel()[len(keys) :]:
        ax.axis("off")
    axs.ravel()[-1].legend(
        [plt.Line2D([], [], color="C3"), plt.Line2D([], [], color="C0")],
        ["paper: mean (solid), 99 % low/high (dotted)", "this run: the same"],
        loc="center",
        fontsize=8,
    )
    fig.tight_layout()
    fig.savefig(rep / "mc_histograms.png", dpi=DPI)
    plt.close(fig)
    return "Table 3 quantities: histograms, the paper's values in red", "mc_histograms.png"


def convergence(rep: Path, c: dict) -> tuple[str, str]:
    keys = list(TABLE3_LABELS)
    fig, axs = plt.subplots(4, 3, figsize=(11, 11))
    order = np.argsort(np.asarray(c["case"], int))
    for ax, key in zip(axs.ravel(), keys, strict=False):
        x = num(c, key)[order]
        x = x[np.isfinite(x)]
        if len(x) >= 2:
            k = np.arange(1, len(x) + 1)
            ax.plot(k, np.cumsum(x) / k, color="C0", lw=1.0, label="mean")
            lo = [np.percentile(x[:j], LOW_P) for j in k]
            hi = [np.percentile(x[:j], HIGH_P) for j in k]
            ax.plot(k, lo, color="C0", ls=":", lw=0.8, label=f"{LOW_P:g} %")
            ax.plot(k, hi, color="C0", ls="--", lw=0.8, label=f"{HIGH_P:g} %")
        for v, ls in zip(PAPER_TABLE3[key], (":", "-", "--"), strict=True):
            ax.axhline(v, color="C3", ls=ls, lw=0.8)
        ax.set_title(TABLE3_LABELS[key], fontsize=7)
        ax.set_xlabel("cases", fontsize=7)
        ax.tick_params(labelsize=7)
    for ax in axs.ravel()[len(keys) :]:
        ax.axis("off")
    axs.ravel()[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(rep / "mc_convergence.png", dpi=DPI)
    plt.close(fig)
    return "Convergence of the mean and the percentiles with the number of cases", (
        "mc_convergence.png"
    )


def touchdown(rep: Path, c: dict, cons) -> tuple[str, str] | None:
    vv, vh = num(c, "final_vertical_velocity_mps"), num(c, "final_horizontal_velocity_mps")
    m = np.isfinite(vv) & np.isfinite(vh)
    if not m.any():
        return None
    box = {con.quantity: con for con in cons}
    cv, ch = box.get("final_vertical_velocity_mps"), box.get("final_horizontal_velocity_mps")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    inside = m.copy()
    if cv is not None and ch is not None:
        ax.plot(
            [0, ch.hi, ch.hi, 0, 0],
            [cv.lo, cv.lo, cv.hi, cv.hi, cv.lo],
            color="C3",
            label="requirement",
        )
        xmax, ymax = 1.5 * ch.hi, 1.5 * cv.hi
        ax.set_xlim(0.0, xmax)
        ax.set_ylim(0.0, ymax)
        inside = m & (vh <= xmax) & (vv <= ymax)
        ok = (vv >= cv.lo) & (vv <= cv.hi) & (vh <= ch.hi)
        ax.scatter(vh[inside & ok], vv[inside & ok], s=8, color="C0", label="inside")
        ax.scatter(
            vh[inside & ~ok], vv[inside & ~ok], s=12, color="C3", marker="x", label="outside"
        )
        out = m & ~inside
        if out.any():
            cases = np.asarray(c["case"])[out]
            txt = ", ".join(
                f"case {int(k)}: {h:.2f} / {v:.1f} m/s"
                for k, h, v in list(zip(cases, vh[out], vv[out], strict=True))[:6]
            )
            ax.text(
                0.02,
                0.02,
                f"off the plot (horizontal / vertical): {txt}",
                fontsize=6,
                transform=ax.transAxes,
                color="C3",
                wrap=True,
            )
    else:
        ax.scatter(vh[m], vv[m], s=8, color="C0")
    ax.set(
        xlabel="horizontal speed at touchdown [m/s]",
        ylabel="vertical speed [m/s]",
        title="Touchdown velocity against the requirement",
    )
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(rep / "mc_touchdown.png", dpi=DPI)
    plt.close(fig)
    return "Touchdown velocities and the requirement box (sec. VI.C)", "mc_touchdown.png"


def footprint(rep: Path, c: dict):
    e, nn = num(c, "touchdown_east_m"), num(c, "touchdown_north_m")
    m = np.isfinite(e) & np.isfinite(nn)
    if not m.any():
        return None, None
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.scatter(e[m] / 1000, nn[m] / 1000, s=8, color="C0", label="touchdown")
    ax.plot([0], [0], "k+", ms=12, label="site")
    ell = ellipse(e, nn)
    axes = None
    if ell is not None:
        x, y, axes = ell
        ax.plot(x / 1000, y / 1000, color="C3", label="99 % ellipse (normal fit)")
    ax.set(xlabel="east [km]", ylabel="north [km]", title="Landing footprint")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(rep / "mc_footprint.png", dpi=DPI)
    plt.close(fig)
    return ("Landing footprint and its dispersion ellipse", "mc_footprint.png"), axes
