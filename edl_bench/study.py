"""`edl study NAME`: one of the paper's analyses, a handful of runs compared on common plots.

    edl study --list
    edl study wind-shear [--mode inprocess|bench] [--out DIR] [--jobs N] [--short] [--publish]

A study is a file config/studies/<name>.yaml: its cases (each a scenario file, readable and
editable; add a case by adding a line) and a shortened form (a few cases, cut short, for
tests and a quick look). Every case is flown with `edl run`'s machinery (in process by
default, cases in parallel on the cores; or on the ROS 2 bench, one after the other) into
its own directory (bag, summary.json, the exact scenario used); then one report overlays
the cases in the paper's figure forms, with a table of every figure the paper states
beside the paper's value (edl_bench/study_report.py).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from edl_bench.provenance import git_revision
from edl_bench.scenario import CONFIG_DIR
from edl_core.params import ParameterError, read_yaml

STUDY_DIR = CONFIG_DIR / "studies"
REPO = CONFIG_DIR.parent


@dataclass(frozen=True)
class Case:
    label: str
    scenario: Path

    @property
    def slug(self) -> str:
        return "".join(c if c.isalnum() else "_" for c in self.label.lower()).strip("_")


@dataclass(frozen=True)
class Study:
    name: str
    description: str
    paper: str
    cases: tuple[Case, ...]
    path: Path
    short_cases: tuple[str, ...] = ()
    short_override: dict = field(default_factory=dict)

    def selected(self, short: bool) -> tuple[Case, ...]:
        if not short:
            return self.cases
        return tuple(c for c in self.cases if c.label in self.short_cases)


def known() -> list[str]:
    return sorted(p.stem for p in STUDY_DIR.glob("*.yaml"))


def _absolute_files(override: dict, base: Path) -> dict:
    out = dict(override)
    if isinstance(out.get("files"), dict):
        out["files"] = {k: str((base / v).resolve()) for k, v in out["files"].items()}
    return out


def load_study(name_or_path: str) -> Study:
    p = Path(name_or_path)
    path = p if p.suffix in (".yaml", ".yml") else STUDY_DIR / f"{name_or_path}.yaml"
    if not path.is_file():
        raise ParameterError(path, [f"no such study (known: {', '.join(known())})"])
    raw = read_yaml(path)
    problems = []
    cases = []
    for i, c in enumerate(raw.get("cases") or []):
        sc = path.parent / str(c.get("scenario", ""))
        if not sc.is_file():
            problems.append(f"cases[{i}].scenario: file not found: {sc.resolve()}")
        cases.append(Case(str(c.get("label", f"case {i}")), sc.resolve()))
    if not cases:
        problems.append("cases: at least one case")
    short = raw.get("short") or {}
    labels = {c.label for c in cases}
    for lab in short.get("cases", []):
        if lab not in labels:
            problems.append(f"short.cases: no case labelled {lab!r}")
    if problems:
        raise ParameterError(path, problems)
    return Study(
        name=str(raw.get("name", path.stem)),
        description=str(raw.get("description", "")),
        paper=str(raw.get("paper", "")),
        cases=tuple(cases),
        path=path.resolve(),
        short_cases=tuple(short.get("cases", [])),
        short_override=_absolute_files(short.get("override") or {}, path.parent),
    )


def case_scenario(study: Study, case: Case, short: bool, case_dir: Path) -> Path:
    """The scenario file a case flies (its own, or a shortened wrapper `base:` it),
    written into the case's directory so the run records exactly what it flew."""
    doc = {"base": str(case.scenario), "name": f"{study.name}/{case.slug}"}
    if short:
        doc.update(study.short_override)
        doc["description"] = f"{case.label} (shortened)"
    path = case_dir / "scenario.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def run_case(scenario: str, mode: str, out: str, seed: int) -> dict:
    """Fly one case into `out` (bag + summary.json); returns the run's result."""
    from edl_bench.bagdata import read_run
    from edl_bench.scenario import load_scenario
    from edl_bench.summary import write_summary

    spec = load_scenario(scenario)
    t0 = time.perf_counter()
    if mode == "bench":
        from edl_bench.launcher import run_bench

        res = run_bench(spec, seed, Path(out))
    else:
        from edl_bench.inprocess import run_inprocess

        res = run_inprocess(spec, seed, Path(out))
    extra = {"wall_time_s": time.perf_counter() - t0}
    write_summary(Path(out), Path(out), spec.name, mode, seed, extra, data=read_run(out))
    return {**res, "out": out}


def run_study(
    study: Study, out: Path, mode: str = "inprocess", jobs: int = 0, short: bool = False,
    seed: int = 0, log=print, publish: Path | None = None,
) -> list[tuple[Case, Path]]:  # fmt: skip
    """Fly every selected case (in parallel in process) and write the report (and copy it,
    with its figures, to `publish`: docs/studies/<name>/ for the committed reports)."""
    from edl_bench.study_report import write_study_report

    out.mkdir(parents=True, exist_ok=True)
    cases = study.selected(short)
    dirs = []
    for c in cases:
        d = out / "cases" / c.slug
        d.mkdir(parents=True, exist_ok=True)
        if any(d.glob("*.mcap")):
            raise FileExistsError(f"{d} already holds a run; choose another --out")
        dirs.append(d)
    scen = [case_scenario(study, c, short, d) for c, d in zip(cases, dirs, strict=True)]
    jobs = jobs or (1 if mode == "bench" else min(len(cases), os.cpu_count() or 1))
    t0 = time.perf_counter()
    args = [(str(s), mode, str(d), seed) for s, d in zip(scen, dirs, strict=True)]
    if jobs <= 1:
        for c, a in zip(cases, args, strict=True):
            r = run_case(*a)
            log(f"edl study: {c.label}: {r['finish_reason']} at {r['sim_time_s']:.1f} s")
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = [pool.submit(run_case, *a) for a in args]
            for c, f in zip(cases, futures, strict=True):
                r = f.result()
                log(f"edl study: {c.label}: {r['finish_reason']} at {r['sim_time_s']:.1f} s")
    results = list(zip(cases, dirs, strict=True))
    page = write_study_report(study, results, out, short=short)
    meta = {
        "study": study.name,
        "mode": mode,
        "seed": seed,
        "short": short,
        "cases": [{"label": c.label, "dir": str(d.relative_to(out))} for c, d in results],
        "wall_time_s": time.perf_counter() - t0,
        "command": " ".join(["edl", "study", study.name, *sys.argv[3:]]) if sys.argv else "",
    }
    (out / "study.json").write_text(json.dumps(meta, indent=1) + "\n")
    with page.open("a") as f:
        f.write(
            f"Made by `{meta['command']}` ({mode}, seed {seed}, {len(results)} cases, "
            f"{meta['wall_time_s']:.0f} s wall) at commit {git_revision(short=True)}; the "
            f"cases' bags and summaries were in `{out.name}/cases/` (not kept in git).\n"
        )
    log(f"edl study: report {page}")
    if publish is not None:
        publish.mkdir(parents=True, exist_ok=True)
        for f in [page, *sorted(out.glob("*.png"))]:
            shutil.copy2(f, publish / f.name)
        log(f"edl study: report copied to {publish}")
    return results


def cmd_study(args: argparse.Namespace) -> int:
    if args.list or not args.name:
        for n in known():
            s = load_study(n)
            print(f"{n:12s} {len(s.cases)} cases  {s.description}  [{s.paper}]")
        return 0
    try:
        study = load_study(args.name)
    except ParameterError as exc:
        print(f"edl study: {exc}", file=sys.stderr)
        return 2
    stamp = time.strftime("%Y%m%d-%H%M%S")
    out = Path(args.out) if args.out else REPO / "bags" / f"study_{study.name}_{stamp}"
    try:
        publish = REPO / "docs" / "studies" / study.name if args.publish else None
        run_study(study, out, args.mode, args.jobs, args.short, args.seed, publish=publish)
    except (ParameterError, FileExistsError) as exc:
        print(f"edl study: {exc}", file=sys.stderr)
        return 2
    return 0


def add_parser(sub) -> None:
    s = sub.add_parser("study", help="run one of the paper's analyses and report it")
    s.add_argument("name", nargs="?", help=f"one of: {', '.join(known())}")
    s.add_argument("--list", action="store_true", help="list the studies")
    s.add_argument("--mode", choices=("inprocess", "bench"), default="inprocess")
    s.add_argument("--out", default=None, help="output directory (default bags/study_<name>_*)")
    s.add_argument("--jobs", type=int, default=0, help="cases in parallel (default: cores)")
    s.add_argument("--short", action="store_true", help="the shortened form (tests, a look)")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument(
        "--publish", action="store_true",
        help="also copy the report and its figures to docs/studies/NAME/ (committed reports)",
    )  # fmt: skip
    s.set_defaults(func=cmd_study)
