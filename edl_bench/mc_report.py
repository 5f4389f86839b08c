"""`edl mc report DIR`: the Monte Carlo's statistics, beside the paper's, as markdown + PNGs.

From DIR/results.parquet (edl_bench/mc.py) alone:
- Table 3 in the paper's form, 99 % low / mean / 99 % high, each with a 95 % confidence
  interval, beside the paper's values. The convention: "99 % low" is the 1st percentile
  and "99 % high" the 99th (each a one-sided 99 % bound, as the paper's text reads them:
  "the 99 % high rates were less than 50 deg/s" means 99 % of cases below), by numpy's
  linear interpolation between order statistics. Intervals: the mean's by the bootstrap
  (scipy.stats.bootstrap, BCa, fixed seed: the report is reproducible), a percentile's
  distribution-free from the order statistics (scipy.stats.quantile_test).
- constraint violations by reason: count, percent and the 95 % Clopper-Pearson interval
  (scipy.stats.binomtest), beside the paper's 3 / 2 / 1 of 2000; cases that did not land
  or failed, each with the command that flies it again;
- event times from the entry interface against the flight's schedule and its 99 % ranges;
- convergence of the mean and the percentiles with the number of cases; histograms with
  the paper's values marked; touchdown velocities against the requirement box; the landing
  footprint with its 99 % dispersion ellipse;
- the inputs that drive each output and each violation: Spearman rank correlation
  (scipy.stats.spearmanr) of every drawn input with it, the strongest first;
- the dispersions: each row's distribution and target, how often it was applied, and a
  warning for every row the scenario could not take.

The statistics are in edl_bench.mc_stats, the figures in edl_bench.mc_plots; this module
holds the paper's figures to compare with and writes the page.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from edl_bench import mc_plots  # noqa: E402
from edl_bench.mc_stats import (  # noqa: E402
    HIGH_P,
    LOW_P,
    columns,
    finite,
    num,
    proportion_ci,
    spearman,
    three_numbers,
)
from edl_bench.metrics import PAPER_TABLE3, TABLE3_LABELS  # noqa: E402
from edl_core.names import Ev  # noqa: E402

# The paper's violations (sec. VI.D), 2000 cases
PAPER_VIOLATIONS = {
    "touchdown_horizontal_speed": 3,
    "deploy_total_aoa": 2,
    "deploy_dynamic_pressure": 1,
}
PAPER_CASES = 2000
# Flight schedule, seconds after entry, and its 99 % ranges (phoenix-mc-inputs.md sec. 3b)
SCHEDULE = {
    Ev.MORTAR_FIRE: (222.0, 13.0),
    Ev.HEATSHIELD_JETTISON: (237.0, 13.0),
    Ev.LEG_DEPLOY: (247.0, 13.0),
    Ev.RADAR_ON: (297.0, math.nan),
    Ev.LANDER_SEPARATION: (396.0, 46.0),
    Ev.CONSTANT_VELOCITY: (421.0, 46.0),
    Ev.TOUCHDOWN: (439.0, 46.0),
}
TABLE1_KEYS = {
    "final_velocity_mps": "Final velocity (m/s)",
    "final_horizontal_velocity_mps": "Final horizontal velocity (m/s)",
    "final_vertical_velocity_mps": "Final vertical velocity (m/s)",
    "max_attitude_from_nadir_on_parachute_deg": "Max attitude from nadir on parachute (deg)",
    "max_rate_on_parachute_dps": "Max rate on parachute (deg/s)",
    "max_rate_after_heatshield_separation_dps": "Max rate after heatshield separation (deg/s)",
    "rate_at_lander_separation_dps": "Rate at lander separation (deg/s)",
    "deploy_mach": "Mach at deploy",
    "deploy_dynamic_pressure_pa": "Dynamic pressure at deploy (Pa)",
    "deploy_agl_m": "Height above ground at deploy (m)",
    "separation_agl_m": "Height above ground at lander separation (m)",
    "max_rate_radar_on_dps": "Max antenna rate with the radar on (deg/s)",
}


# ------------------------------------------------------------------ statistics
# A Table 3 figure further than this from the paper's is listed with its reason below.
MISS_FRACTION = 0.30
_DEPLOY_WHY = (
    "the capsule reaches deploy nearly trimmed. Its angle of attack and rates at mortar "
    "fire come from the entry: the capsule's supersonic pitch damping (an estimate, "
    "config/vehicle/phoenix_aero.yaml: slightly unstable for Mach 1.5-3), the entry RCS "
    "rate damping, and the capsule dispersions. The paper takes these from its "
    "single-body analysis, whose inputs are not public; our estimates of them "
    "(config/dispersions/phoenix_mc.yaml, group single_body) disperse less."
)
_SWING_WHY = (
    "the opening swing is softer than the paper's. The canopy's estimated CN table gives "
    "no restoring moment below its 10 deg trim (docs/swing.md). The deploy-condition "
    "dispersions reach the paper's figures only at their combined 3 sigma "
    "(docs/studies/deploy: 67 deg/s against Table 1's 77.5). The yaw rate also comes "
    "mostly from the mortar's yaw and the winds, since every other deploy condition acts "
    "in the pitch plane."
)
MISS_WHY = {
    "total_aoa_at_deploy_deg": _DEPLOY_WHY,
    "pitch_yaw_rate_at_deploy_dps": _DEPLOY_WHY,
    "max_pitch_rate_deploy_to_heatshield_dps": _SWING_WHY,
    "max_yaw_rate_deploy_to_heatshield_dps": _SWING_WHY,
    "max_total_aoa_deploy_to_heatshield_deg": (
        "the spread, not the mean, is narrower: " + _SWING_WHY
    ),
    "pitch_yaw_rate_at_heatshield_dps": (
        "the capsule's rates at heatshield jettison are what is left of the opening swing "
        "15 s later: " + _SWING_WHY
    ),
    "pitch_yaw_rate_at_lander_separation_dps": (
        "the rates under the parachute before separation are set by the swing and the "
        "winds: " + _SWING_WHY
    ),
    "total_aoa_at_lander_separation_deg": (
        "a narrower spread (the low percentile higher, the high one lower): the canopy "
        "flies at its 10 deg trim, so the capsule rarely hangs straight in the relative wind, "
        "and the soft swing rarely adds much to it (docs/swing.md)."
    ),
    "total_aoa_at_heatshield_deg": (
        "a narrower spread: the canopy's 10 deg trim keeps the capsule's angle of attack "
        "near 7-12 deg after the opening in every case, and the soft swing rarely adds "
        "much to it (docs/swing.md)."
    ),
    "pitch_angle_at_lander_separation_deg": (
        "a narrower spread: the capsule hangs closer to vertical at separation for the "
        "same reason as the rates."
    ),
}


# ------------------------------------------------------------------ the page
def _fmt(x: float, nd: int = 3) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{x:.{nd}f}"


def _ci(c: tuple[float, float], nd: int = 2) -> str:
    lo, hi = c
    if not (math.isfinite(lo) or math.isfinite(hi)):
        return ""
    return f" [{_fmt(lo, nd)}, {_fmt(hi, nd)}]"


def _pct_ci(lo: float, hi: float) -> str:
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "–"
    return f"{100 * lo:.2f}-{100 * hi:.2f} %"


def numeric_inputs(c: dict, disp) -> dict[str, np.ndarray]:
    """Every drawn input as numbers (a file choice as one 0/1 indicator per option), for
    the rank correlations; rows not applied anywhere are left out."""
    out = {}
    for r in disp.rows:
        key = f"in_{r.name}"
        if key not in c or not np.any(np.asarray(c.get(f"applied_{r.name}", []), bool)):
            continue
        if r.distribution == "choice":
            vals = np.asarray(c[key], dtype=object)
            for p in r.options:
                out[f"{r.name}={p.stem}"] = (vals == p.stem).astype(float)
        else:
            out[r.name] = num(c, key)
    return out


def write_report(out: Path) -> Path:
    """DIR/report/report.md and its PNGs; returns the page's path."""
    from edl_bench.constraints import load_constraints
    from edl_bench.dispersions import load_dispersions
    from edl_bench.mc import load_manifest, read_results

    out = Path(out)
    man = load_manifest(out)
    table = read_results(out)
    c = columns(table)
    disp = load_dispersions(man["dispersions"])
    cons = load_constraints(man["constraints"])
    rep = out / "report"
    rep.mkdir(parents=True, exist_ok=True)
    n = len(c["case"])
    status = np.asarray(c["status"], dtype=object)
    flown = status != "failed"
    lines: list[str] = []
    w = lines.append
    counts = {s: int(np.sum(status == s)) for s in ("ok", "violated", "incomplete", "failed")}
    w(f"# Monte Carlo: {Path(man['scenario']).stem}, seed {man['seed']}")
    w("")
    w(
        f"{n} of {man['cases']} cases flown: {counts['ok']} ok, {counts['violated']} violating "
        f"a constraint, {counts['incomplete']} not landed (the run ended at max_time), "
        f"{counts['failed']} failed (raised). Scenario `{man['scenario']}`; dispersions "
        f"`{man['dispersions']}`; constraints `{man['constraints']}`; code {man['git']}."
    )
    wall = num(c, "wall_time_s")
    if np.any(np.isfinite(wall)):
        w(
            f"Wall time per case: mean {np.nanmean(wall):.1f} s (sum {np.nansum(wall) / 3600:.2f} "
            "worker-hours)."
        )
    w("")
    # -------------------------------------------------------------- dispersions not applied
    na: dict[str, tuple[int, str]] = {}
    for s in c.get("not_applied_json", []):
        for k, why in (json.loads(s) if s else {}).items():
            na[k] = (na.get(k, (0, why))[0] + 1, why)
    if na:
        w(
            "**Warning: dispersions not applied.** These rows of the dispersion file were drawn "
            "and recorded but the scenario's files have no parameter for them, so they did not "
            "act on the flight:"
        )
        w("")
        for k, (cnt, why) in sorted(na.items()):
            w(f"- `{k}` ({cnt} of {n} cases): {why}")
        w("")
    # -------------------------------------------------------------- Table 3
    w("## Table 3: output statistics")
    w("")
    w(
        f"Our 99 % low / high are the {LOW_P:g}st / {HIGH_P:g}th percentiles of the cases (each a "
        "one-sided 99 % bound, as the paper's text reads them: \"by lander separation, the 99 % "
        'high rates had reduced to less than 35 deg/s"); the alternative reading, the '
        "central 99 % (0.5th / 99.5th), is a little wider. Brackets: 95 % confidence intervals "
        "(mean: bootstrap BCa; percentiles: order statistics, '–' where too few cases bound "
        "them). Definitions: edl_bench/metrics.py (chute deploy = mortar fire; values at an "
        "event are the truth's state at the cycle the pyro acts; pitch and yaw rates are the "
        "carrier's body rates q and r; total AoA is the angle of its x axis from the "
        "air-relative velocity; pitch angle is the x axis's elevation above the local "
        "horizontal, negative below)."
    )
    w("")
    w("| parameter | n | 99% low | mean | 99% high | paper 99% low | paper mean | paper 99% high |")
    w("|---|---|---|---|---|---|---|---|")
    t3 = {}
    for key, label in TABLE3_LABELS.items():
        s = three_numbers(num(c, key))
        t3[key] = s
        p = PAPER_TABLE3[key]
        w(
            f"| {label} | {s['n']} | {_fmt(s['low'])}{_ci(s['low_ci'])} | {_fmt(s['mean'])}"
            f"{_ci(s['mean_ci'])} | {_fmt(s['high'])}{_ci(s['high_ci'])} | {p[0]} | {p[1]} | "
            f"{p[2]} |"
        )
    w("")
    # the figures more than 30 % from the paper's (mean, 99 % low or high), and why
    off = []
    for key, label in TABLE3_LABELS.items():
        s, p = t3[key], PAPER_TABLE3[key]
        for j, (name, mine) in enumerate((("99% low", s["low"]), ("mean", s["mean"]),
                                          ("99% high", s["high"]))):  # fmt: skip
            ref = p[j]
            if math.isfinite(mine) and ref != 0 and abs(mine - ref) > MISS_FRACTION * abs(ref):
                off.append((key, label, name, mine, ref))
    if off:
        w(f"### Figures more than {100 * MISS_FRACTION:.0f} % from the paper's, and why")
        w("")
        w("| parameter | figure | ours | paper | difference |")
        w("|---|---|---|---|---|")
        for _, label, name, mine, ref in off:
            w(f"| {label} | {name} | {mine:.3f} | {ref} | {100 * (mine - ref) / abs(ref):+.0f} % |")
        w("")
        for key in dict.fromkeys(k for k, *_ in off):
            w(f"- **{TABLE3_LABELS[key]}**: {MISS_WHY.get(key, 'not explained yet.')}")
        w("")
    # -------------------------------------------------------------- violations
    w("## Constraint violations")
    w("")
    w("| constraint | limit | source | evaluated | violated | percent | 95 % interval | paper |")
    w("|---|---|---|---|---|---|---|---|")
    viol = {}
    for con in cons:
        st = np.asarray(c.get(f"status_{con.name}", np.full(n, "n/a")), dtype=object)
        ev = int(np.sum((st == "ok") | (st == "violated")))
        k = int(np.sum(st == "violated"))
        viol[con.name] = st == "violated"
        lo, hi = proportion_ci(k, ev)
        paper = PAPER_VIOLATIONS.get(con.name)
        ptxt = f"{paper} of {PAPER_CASES} ({100 * paper / PAPER_CASES:.2f} %)" if paper else "–"
        pct = f"{100 * k / ev:.2f} %" if ev else "–"
        w(
            f"| {con.label} | {con.describe()} | {'; '.join(con.sources)} | {ev} | {k} | {pct} | "
            f"{_pct_ci(lo, hi)} | {ptxt} |"
        )
    any_v = status == "violated"
    lo, hi = proportion_ci(int(any_v.sum()), int(flown.sum()))
    w(
        f"| any constraint | | | {int(flown.sum())} | {int(any_v.sum())} | "
        f"{(100 * any_v.sum() / max(flown.sum(), 1)):.2f} % | {_pct_ci(lo, hi)} | "
        "6 of 2000 (0.30 %) |"
    )
    w("")
    # -------------------------------------------------------------- event times
    t_entry = num(c, "t_sim_entry_s")
    if np.any(np.isfinite(t_entry)):
        w("## Event times from the entry interface")
    else:
        w("## Event times from the start of the run (it starts after the entry interface)")
        t_entry = np.zeros(n)
    w("")
    w("| event | n | 1 % | mean | 99 % | flight schedule | its 99 % range |")
    w("|---|---|---|---|---|---|---|")
    for ev, (nom, pm) in SCHEDULE.items():
        src = "fsw" if ev in (Ev.RADAR_ON, Ev.CONSTANT_VELOCITY) else "sim"
        x = num(c, f"t_{src}_{ev}_s") - t_entry
        s = three_numbers(x)
        rng = f"+-{pm:g} s" if math.isfinite(pm) else "–"
        w(
            f"| {ev} ({src}) | {s['n']} | {_fmt(s['low'], 1)} | {_fmt(s['mean'], 1)} | "
            f"{_fmt(s['high'], 1)} | E+{nom:g} s | {rng} |"
        )
    w("")
    # -------------------------------------------------------------- other figures
    w("## Touchdown and other figures")
    w("")
    w("| figure | n | 1 % | mean | 99 % |")
    w("|---|---|---|---|---|")
    for key, label in TABLE1_KEYS.items():
        s = three_numbers(num(c, key))
        w(f"| {label} | {s['n']} | {_fmt(s['low'])} | {_fmt(s['mean'])} | {_fmt(s['high'])} |")
    w("")
    # -------------------------------------------------------------- plots
    pngs = []
    pngs.append(mc_plots.histograms(rep, c, t3))
    pngs.append(mc_plots.convergence(rep, c))
    td = mc_plots.touchdown(rep, c, cons)
    if td:
        pngs.append(td)
    fp, ell = mc_plots.footprint(rep, c)
    if fp:
        pngs.append(fp)
    for title, name in pngs:
        w(f"### {title}")
        w("")
        w(f"![{title}]({name})")
        w("")
    if ell is not None:
        w(
            f"99 % landing ellipse (normal fit): {ell['major_m'] / 1000:.1f} km by "
            f"{ell['minor_m'] / 1000:.1f} km, major axis at azimuth "
            f"{ell['major_azimuth_deg']:.0f} deg, centred {ell['centre_east_m'] / 1000:.2f} km "
            f"east, {ell['centre_north_m'] / 1000:.2f} km north of the site (the published 3-sigma "
            "ellipse: about 70-100 km by 20 km)."
        )
        w("")
    # -------------------------------------------------------------- drivers
    ins = numeric_inputs(c, disp)
    w("## What drives each output (Spearman rank correlation)")
    w("")
    w(
        "The three inputs most correlated with each output (rho, and the two-sided p-value); "
        "|rho| well below 0.1 is noise at a few hundred cases."
    )
    w("")
    w("| output | n | strongest inputs |")
    w("|---|---|---|")
    outs = list(TABLE3_LABELS) + [
        "final_vertical_velocity_mps",
        "final_horizontal_velocity_mps",
        "deploy_dynamic_pressure_pa",
        "deploy_mach",
        "touchdown_east_m",
        "touchdown_north_m",
    ]
    for key in outs:
        y = num(c, key)
        top = spearman(ins, y)[:3]
        n_y = int(np.sum(np.isfinite(y)))
        txt = "; ".join(f"{nm} {rho:+.2f} (p {p:.2g})" for nm, rho, p, _ in top) or "–"
        w(f"| {key} | {n_y} | {txt} |")
    for con in cons:
        v = viol[con.name]
        if v.any():
            top = spearman(ins, v.astype(float))[:3]
            txt = "; ".join(f"{nm} {rho:+.2f} (p {p:.2g})" for nm, rho, p, _ in top) or "–"
            w(f"| violation: {con.name} | {int(flown.sum())} | {txt} |")
    w("")
    # -------------------------------------------------------------- cases to look at
    d = str(out)
    w("## Cases to look at")
    w("")
    bad = [i for i in range(n) if status[i] in ("violated", "failed", "incomplete")]
    if not bad:
        w("None: every case landed inside every constraint.")
    else:
        w(
            "Each command flies the case again alone, with its full bag, and compares it with its "
            "row (`--mode bench`: on the ROS 2 bench)."
        )
        w("")
        w("| case | status | why | command |")
        w("|---|---|---|---|")
        shown = 0
        for i in bad:
            case = int(c["case"][i])
            why = str(c.get("violations", [""] * n)[i] or "")
            if status[i] == "failed":
                why = str(c.get("error", [""] * n)[i]).replace("|", "/").replace("\n", " ")[:160]
            elif status[i] == "incomplete":
                why = f"no touchdown ({c.get('finish_reason', [''] * n)[i]})"
            w(f"| {case} | {status[i]} | {why} | `edl mc case {d} {case}` |")
            shown += 1
            if shown >= 200:
                w(f"| ... | | {len(bad) - shown} more | |")
                break
    w("")
    # -------------------------------------------------------------- the inputs
    w("## Dispersions")
    w("")
    w("| row | group | distribution | targets | applied | drawn mean | drawn std | sources |")
    w("|---|---|---|---|---|---|---|---|")
    for r in disp.rows:
        app = np.asarray(c.get(f"applied_{r.name}", np.zeros(n, bool)), dtype=object)
        n_app = int(np.sum(app == True))  # noqa: E712 - object array of bools and None
        x = num(c, f"in_{r.name}") if r.distribution != "choice" else np.array([])
        tg = ", ".join(f"`{t.where}`" for t in r.targets)
        w(
            f"| {r.name} | {r.group} | {r.describe()} | {tg} | {n_app} of {n} | "
            f"{_fmt(float(np.mean(finite(x))) if len(finite(x)) else math.nan, 4)} | "
            f"{_fmt(float(np.std(finite(x), ddof=1)) if len(finite(x)) > 1 else math.nan, 4)} | "
            f"{'; '.join(r.sources)} |"
        )
    w("")
    w(
        "The IMU's turn-on errors and random walks and the radar's noise are drawn by the models "
        "from each case's run seed (`run_seed` in the table: edl_core.seeds.case_seed of the "
        "campaign seed and the case index), so they are dispersed case by case too."
    )
    page = rep / "report.md"
    page.write_text("\n".join(lines) + "\n")
    return page
