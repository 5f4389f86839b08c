"""`edl report BAG_DIR`: the run's plots and a markdown page, made from the bag alone.

Plots as in the paper's figures: altitude against velocity; capsule and parachute total
angle of attack and attitude from nadir; capsule body rates; line tensions and the
parachute drag around opening; radar validity and the antenna rate against 100 deg/s;
navigation error against truth (the bag's fsw/nav against its truth/state);
the event timeline beside the flight's nominal schedule. The page carries a table of
touchdown figures in the form of the paper's Table 1 ("None" wind column).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from edl_bench.bagdata import RunData, nadir_angle, read_run  # noqa: E402
from edl_bench.summary import JETTISONED, figures  # noqa: E402
from edl_core.names import Ev  # noqa: E402

# Flight's nominal schedule, seconds after entry (NASA EDL schedule 2008, phoenix-data.md)
SCHEDULE = {
    Ev.MORTAR_FIRE: 222.0,
    Ev.HEATSHIELD_JETTISON: 237.0,
    Ev.LEG_DEPLOY: 247.0,
    Ev.RADAR_ON: 297.0,
    Ev.LANDER_SEPARATION: 396.0,
    Ev.CONSTANT_VELOCITY: 421.0,
    Ev.TOUCHDOWN: 439.0,
}
# The paper's Table 1, "None" wind column
PAPER_TABLE1 = {
    "Final Velocity (m/s)": 2.611,
    "Final Horizontal Velocity (m/s)": 0.584,
    "Final Vertical Velocity (m/s)": 2.545,
    "Max Attitude from Nadir on Parachute (deg)": 17.072,
    "Max Rate on Parachute (deg/s)": 77.461,
    "Max Rate after Heatshield Separation (deg/s)": 20.481,
    "Rate at Lander separation (deg/s)": 7.129,
}
RATE_LIMIT_DPS = 100.0  # the radar's sensitivity (paper, sec. I)


@dataclass(frozen=True)
class PlottedLine:
    """One line as drawn on a report plot, in the plot's units (so tests can check what a
    figure shows, not only that it exists)."""

    axes: int  # index of its axes in the figure
    label: str  # matplotlib's label ("_child<n>" when the line has none)
    x: np.ndarray
    y: np.ndarray
    marker: str


def _series(data: RunData) -> dict:
    """Per-cycle arrays for the plots, in the plots' units (deg, deg/s)."""
    tr = data.truth
    if tr is None:
        return {"t": np.zeros(0)}
    return {
        "t": tr.t,
        "alt": tr.agl,
        "speed": np.linalg.norm(tr.v_enu, axis=1),
        "cap_aoa": np.degrees(tr.aoa),
        "chute_aoa": np.degrees(tr.chute_aoa),
        "cap_nadir": np.degrees(nadir_angle(tr.q_enu)),
        "chute_nadir": np.degrees(nadir_angle(tr.chute_q_enu, axis_up=True)),
        "rates": np.degrees(tr.w),
        "tensions": tr.line_peak,
        "drag": tr.chute_drag,
        "radar_t": np.array([r.t for r in data.radar]),
        "radar_valid": np.array([1.0 if r.altitude_valid else 0.0 for r in data.radar]),
    }


def _event_times(events) -> dict[str, float]:
    out: dict[str, float] = {}
    for e in events:
        out.setdefault(str(e.name), e.t)
    return out


def _mark_events(ax, ev: dict[str, float], t0: float, names=None) -> None:
    for name, te in ev.items():
        if names is None or name in names:
            ax.axvline(te - t0, color="0.7", lw=0.6, ls=":")


def make_plots(
    s: dict, ev: dict[str, float], out: Path, plotted: dict | None = None
) -> list[tuple[str, str]]:
    """The report's PNGs in `out`; returns (file, title) of each. `plotted`, if given,
    receives the lines of each figure as drawn: plotted[file] = [PlottedLine, ...]."""
    t_e = ev.get(Ev.ENTRY, 0.0)
    tt = s["t"] - t_e
    made = []

    def save(fig, name, title):
        if plotted is not None:
            plotted[name] = [
                PlottedLine(
                    i,
                    str(ln.get_label()),
                    np.asarray(ln.get_xdata(), float),
                    np.asarray(ln.get_ydata(), float),
                    str(ln.get_marker()),
                )
                for i, ax in enumerate(fig.axes)
                for ln in ax.get_lines()
            ]
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        made.append((name, title))

    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(s["speed"], s["alt"] / 1000.0)
    ax.set_xscale("log")
    ax.set(
        xlabel="ground-relative speed [m/s]",
        ylabel="altitude above ground [km]",
        title="Altitude against velocity",
    )
    ax.grid(True, which="both", alpha=0.3)
    save(fig, "altitude_velocity.png", "Altitude against velocity (as the paper's Fig. 14)")

    sel = tt > (ev.get(Ev.MORTAR_FIRE, t_e) - t_e - 5.0)
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axs[0].plot(tt[sel], s["cap_aoa"][sel], label="capsule")
    axs[0].plot(tt[sel], s["chute_aoa"][sel], label="parachute")
    axs[0].set(ylabel="total AoA [deg]", title="Total angle of attack and attitude")
    axs[0].legend()
    axs[1].plot(tt[sel], s["cap_nadir"][sel], label="capsule x axis from nadir")
    axs[1].plot(tt[sel], s["chute_nadir"][sel], label="parachute axis from vertical")
    axs[1].set(xlabel="time after entry [s]", ylabel="attitude [deg]")
    axs[1].legend()
    for a in axs:
        _mark_events(a, ev, t_e)
        a.grid(alpha=0.3)
    save(
        fig,
        "aoa_attitude.png",
        "Capsule and parachute angle of attack and attitude (Figs. 13, 16-18)",
    )

    fig, ax = plt.subplots(figsize=(8, 4))
    for i, lab in enumerate(("roll p", "pitch q", "yaw r")):
        ax.plot(tt[sel], s["rates"][sel, i], lw=0.8, label=lab)
    ax.set(xlabel="time after entry [s]", ylabel="body rate [deg/s]", title="Capsule body rates")
    _mark_events(ax, ev, t_e)
    ax.legend()
    ax.grid(alpha=0.3)
    save(fig, "body_rates.png", "Capsule (lander carrier) body rates (Fig. 12)")

    if Ev.MORTAR_FIRE in ev:
        tm = ev[Ev.MORTAR_FIRE]
        w = (s["t"] > tm - 1.0) & (s["t"] < tm + 12.0)
        fig, ax = plt.subplots(figsize=(8, 4))
        for name, arr in s["tensions"].items():
            ax.plot(s["t"][w] - tm, arr[w] / 1000.0, lw=0.8, label=f"{name} tension")
        ax.plot(s["t"][w] - tm, s["drag"][w] / 1000.0, "k--", lw=1.0, label="parachute drag")
        ax.axhline(47.0, color="r", lw=0.8, ls=":", label="paper peak ~47 kN")
        ax.set(
            xlabel="time after mortar fire [s]",
            ylabel="force [kN]",
            title="Line tensions and parachute drag at opening",
        )
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        save(fig, "opening_loads.png", "Line tensions and parachute drag at opening (Fig. 11)")

    fig, ax = plt.subplots(figsize=(8, 4))
    rate_norm = np.linalg.norm(s["rates"], axis=1)
    ax.plot(tt, rate_norm, lw=0.8, label="antenna (lander) rate |w|")
    ax.axhline(RATE_LIMIT_DPS, color="r", ls="--", lw=0.8, label="100 deg/s radar limit")
    ax.set(
        xlabel="time after entry [s]",
        ylabel="rate [deg/s]",
        title="Radar validity and antenna rate",
    )
    ax2 = ax.twinx()
    ax2.fill_between(
        s["radar_t"] - t_e,
        0,
        s["radar_valid"],
        color="g",
        alpha=0.2,
        step="post",
        label="radar altitude valid",
    )
    ax2.set_ylim(0, 1.05)
    ax2.set_ylabel("valid")
    if Ev.RADAR_ON in ev or Ev.LANDER_SEPARATION in ev:
        lo = ev.get(Ev.RADAR_ON, ev.get(Ev.LEG_DEPLOY, t_e)) - t_e - 20
        ax.set_xlim(left=max(lo, tt[0]))
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, "radar_rate.png", "Radar validity and the antenna rate against 100 deg/s")

    fig, ax = plt.subplots(figsize=(8, 3.2))
    names = [n for n in SCHEDULE if n in ev]
    for i, n in enumerate(names):
        ax.plot([SCHEDULE[n]], [i], "o", color="0.6")
        ax.plot([ev[n] - t_e], [i], "s", color="C0")
    ax.set_yticks(range(len(names)), names)
    ax.set(
        xlabel="time after entry [s]",
        title="Events: this run (squares) and the flight's nominal schedule (circles)",
    )
    ax.grid(alpha=0.3)
    save(fig, "timeline.png", "Event timeline beside the flight's nominal schedule")
    return made


def nav_error_plot(data: RunData, ev: dict[str, float], out: Path) -> tuple[str, str] | str:
    """Navigation error against truth, from the bag alone: the flight software's own
    navigation solution (fsw/nav) against the bag's truth of the same cycle
    (edl_bench.naverr). Returns the plot entry, or the reason it could not be made."""
    from edl_bench.naverr import from_run

    if not any(n.valid for n in data.nav):
        return "the bag holds no valid navigation solution (fsw/nav)"
    try:
        res = from_run(data)
    except ValueError as exc:
        return f"could not be computed ({exc})"
    cyc = res["cycles"]
    if not cyc:
        return "no navigation cycles"
    t_e = ev.get(Ev.ENTRY, 0.0)
    e = res["errors"]
    t = np.array([e[c]["t"] for c in cyc]) - t_e
    fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    axs[0].semilogy(t, [abs(e[c]["altitude_m"]) for c in cyc], lw=0.8, label="|altitude|")
    axs[0].semilogy(
        t, [e[c]["altitude_sigma_m"] for c in cyc], lw=0.8, ls="--", label="filter 1-sigma"
    )
    axs[0].set(ylabel="altitude error [m]", title="Navigation error against truth (IMU point)")
    axs[1].semilogy(
        t, [abs(e[c]["vertical_velocity_mps"]) for c in cyc], lw=0.8, label="|vertical|"
    )
    axs[1].semilogy(t, [e[c]["horizontal_velocity_mps"] for c in cyc], lw=0.8, label="horizontal")
    axs[1].set(ylabel="velocity error [m/s]")
    axs[2].plot(t, [e[c]["attitude_deg"] for c in cyc], lw=0.8)
    axs[2].set(xlabel="time after entry [s]", ylabel="attitude error [deg]")
    for a in axs:
        _mark_events(a, ev, t_e)
        a.grid(alpha=0.3, which="both")
    axs[0].legend(fontsize=8)
    axs[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "nav_error.png", dpi=110)
    plt.close(fig)
    return ("nav_error.png", "Navigation error against truth")


def _num(x) -> str:
    return "-" if x is None else f"{x:.1f}"


def table1(f: dict) -> list[tuple[str, float | None, float]]:
    v, h = f.get("touchdown_vertical_speed_mps"), f.get("touchdown_horizontal_speed_mps")
    mine = {
        "Final Velocity (m/s)": math.hypot(v, h) if v is not None and h is not None else None,
        "Final Horizontal Velocity (m/s)": h,
        "Final Vertical Velocity (m/s)": v,
        "Max Attitude from Nadir on Parachute (deg)": f.get(
            "max_attitude_from_nadir_on_parachute_deg"
        ),
        "Max Rate on Parachute (deg/s)": f.get("max_capsule_rate_on_parachute_dps"),
        "Max Rate after Heatshield Separation (deg/s)": f.get(
            "max_rate_after_heatshield_separation_dps"
        ),
        "Rate at Lander separation (deg/s)": f.get("rate_at_separation_dps"),
    }
    return [(k, mine[k], PAPER_TABLE1[k]) for k in PAPER_TABLE1]


def jettisoned_table(f: dict) -> list[str]:
    """Where the jettisoned bodies came down, relative to the lander (recontact)."""
    rows = []
    for body in JETTISONED:
        if f"{body}_ground_contact_time_s" in f:
            rows.append(
                f"| {body} | {f[f'{body}_ground_contact_time_s']:.2f} | "
                f"{f[f'{body}_impact_speed_mps']:.1f} | "
                f"{_num(f.get(f'{body}_east_of_lander_m'))} | "
                f"{_num(f.get(f'{body}_north_of_lander_m'))} | "
                f"{_num(f.get(f'{body}_distance_from_lander_m'))} |"
            )
        elif f"{body}_altitude_at_end_m" in f:
            rows.append(
                f"| {body} | still {f[f'{body}_altitude_at_end_m']:.0f} m up at the end | | | | |"
            )
    if not rows:
        return []
    return [
        "## Jettisoned bodies on the ground (recontact)",
        "",
        "| body | ground contact [s] | impact speed [m/s] | east of lander [m] | "
        "north of lander [m] | distance [m] |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        "CG positions, site ENU, against the lander's at touchdown; each body rests where its "
        "CG met the ground (sim_node/ground.py: no bounce or roll).",
        "",
    ]


def timing_section(bag_dir: Path, out: Path) -> list[str]:
    """A real-time run's timing statistics (/diagnostics: each node's cumulative p50, p99
    and max, published as it flies): the last of each node as a table, and their history
    against sim time as a plot. Nothing for a lock-step run (no /diagnostics)."""
    from edl_ros import convert
    from edl_ros.bag import read_messages, summary_topics
    from edl_ros.timing import DIAGNOSTICS_TYPE

    listed = summary_topics(bag_dir)  # a lock-step bag: no /diagnostics, no full read
    if listed is not None and "/diagnostics" not in listed:
        return []
    hist: dict[str, dict[str, list[tuple[float, float]]]] = {}
    last: dict[str, dict[str, str]] = {}
    t0 = None
    for m in read_messages(bag_dir, ["/diagnostics"], decode=False):
        t0 = m.log_time_ns if t0 is None else t0
        t = (m.log_time_ns - t0) * 1e-9
        for st in convert.decode(DIAGNOSTICS_TYPE, m.data).status:
            node = str(st.hardware_id)
            last[node] = {kv.key: kv.value for kv in st.values}
            for kv in st.values:
                if kv.key.endswith("_ms"):
                    try:
                        v = float(kv.value)
                    except ValueError:
                        continue
                    hist.setdefault(node, {}).setdefault(kv.key, []).append((t, v))
    if not last:
        return []
    nodes = sorted(hist)
    fig, axs = plt.subplots(len(nodes), 1, figsize=(9, 3.2 * len(nodes)), squeeze=False)
    for ax, node in zip(axs[:, 0], nodes, strict=True):
        for key, pts in sorted(hist[node].items()):
            a = np.asarray(pts)
            ax.plot(a[:, 0], a[:, 1], lw=0.9, label=key)
        budget = last[node].get("cycle_budget_ms")
        if budget is not None:
            ax.axhline(float(budget), color="r", ls=":", lw=0.8, label="cycle budget")
        ax.set(xlabel="time from the first status [s]", ylabel="ms", yscale="log",
               title=f"{node}: timing statistics so far (cumulative)")  # fmt: skip
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "timing.png", dpi=110)
    plt.close(fig)
    lines = ["## Timing (real-time pacing, /diagnostics)", "", "| node | statistic | value |",
             "|---|---|---|"]  # fmt: skip
    for node in sorted(last):
        for k, v in last[node].items():
            lines.append(f"| {node} | `{k}` | {v} |")
    lines += ["", "![Timing statistics](timing.png)", ""]
    return lines


def write_report(
    bag_dir: Path,
    out: Path | None = None,
    data: RunData | None = None,
    plotted: dict | None = None,
) -> Path:
    """report/report.md and its plots from the bag; `plotted` as in make_plots."""
    bag_dir = Path(bag_dir)
    out = Path(out) if out else bag_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    data = data or read_run(bag_dir)
    f = figures(data)
    ev = _event_times(data.events)
    s = _series(data)
    plots = make_plots(s, ev, out, plotted) if len(s["t"]) else []
    nav_note = ""
    nav = nav_error_plot(data, ev, out)
    if isinstance(nav, tuple):
        plots.append(nav)
    else:
        nav_note = f"Navigation error against truth: {nav}."
    t_e = ev.get(Ev.ENTRY, 0.0)
    lines = [f"# EDL run report: {bag_dir.name}", "", f"Bag: `{bag_dir}`", ""]
    lines += [
        "## Touchdown and parachute figures (the paper's Table 1, 'None' wind)",
        "",
        "| quantity | this run | paper (None) |",
        "|---|---|---|",
    ]
    for k, mine, paper in table1(f):
        lines.append(f"| {k} | {'-' if mine is None else f'{mine:.3f}'} | {paper:.3f} |")
    lines += [
        "",
        "Touchdown requirement: vertical speed above 1.4 and below 3 m/s, horizontal below 1 m/s.",
        "",
        "'Max Attitude from Nadir on Parachute' runs from the first cycle the flight path is "
        "steeper than -80 deg to lander separation (edl_bench/metrics.py: from line stretch the "
        "attitude follows the still-inclined path); from line stretch it is "
        f"{_num(f.get('max_attitude_from_nadir_from_line_stretch_deg'))} deg.",
        "",
    ]
    lines += jettisoned_table(f)
    lines += [
        "## Events",
        "",
        "| event | source | sim time [s] | after entry [s] | flight schedule [s] |",
        "|---|---|---|---|---|",
    ]
    for e in data.events:
        sch = SCHEDULE.get(str(e.name))
        lines.append(
            f"| {e.name} | {e.source} | {e.t:.3f} | {e.t - t_e:.2f} | "
            f"{'' if sch is None else f'{sch:.0f}'} |"
        )
    lines += ["", "## Figures", ""]
    for k in sorted(f):
        lines.append(f"- `{k}`: {f[k]:.4g}")
    lines += [""]
    lines += timing_section(bag_dir, out)
    for name, title in plots:
        lines += [f"### {title}", "", f"![{title}]({name})", ""]
    if nav_note:
        lines += [nav_note, ""]
    page = out / "report.md"
    page.write_text("\n".join(lines) + "\n")
    return page
