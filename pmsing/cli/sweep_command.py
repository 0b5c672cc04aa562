"""``pmsing sweep`` and ``pmsing plot-study``: studies of many cases on Dask, and their maps."""

from __future__ import annotations

import argparse
import os

from .arguments import number, output_file, print_json
from .commands import help_for
from .progress import progress_bar

SWEEP_HELP = help_for("sweep")
PLOT_HELP = help_for("plot-study")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    s = subparsers.add_parser("sweep", help=SWEEP_HELP, description=SWEEP_HELP + ".",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing sweep studies/leg_pair_crossings.yaml --out legs.parquet
  pmsing sweep studies/leg_pair_crossings.yaml --out legs.parquet --workers 1
  pmsing sweep studies/leg_pair_crossings.yaml --out legs.parquet --scheduler tcp://10.0.0.5:8786

The results are a directory of Parquet files, one row per case (pandas.read_parquet reads it); a rerun
computes only the cases missing from it. A cluster: 'dask scheduler' on one machine, 'dask worker
tcp://HOST:8786' on each of the others (or dask-jobqueue on a batch system), then --scheduler.""")
    s.add_argument("study", metavar="STUDY.yaml", help="study file (robot, compute, paths; see studies/)")
    s.add_argument("--out", required=True, metavar="RESULTS.parquet", help="results directory (created; reused on reruns)")
    s.add_argument("--workers", type=number("workers", 1, 4096, integer=True), metavar="N",
                   help="worker processes of the local cluster (default: one per core)")
    s.add_argument("--scheduler", metavar="ADDRESS",
                   help="an existing Dask scheduler, e.g. tcp://HOST:8786 (default: a local cluster on 127.0.0.1)")
    s.add_argument("--json", action="store_true", help="print the summary as JSON")
    s.set_defaults(run=run_sweep)

    p = subparsers.add_parser("plot-study", help=PLOT_HELP, description=PLOT_HELP + ".",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing plot-study legs.parquet --out legs_map.png""")
    p.add_argument("results", metavar="RESULTS.parquet", help="results directory written by 'pmsing sweep'")
    p.add_argument("--out", required=True, metavar="MAP.png", type=output_file("--out"),
                   help="figure to write (.png, .svg or .pdf)")
    p.add_argument("--json", action="store_true", help="print the counts as JSON")
    p.set_defaults(run=run_plot)


def run_sweep(args: argparse.Namespace) -> int:
    from ..studies.engine import run_study
    from ..studies.study_file import load_study

    study = load_study(args.study)
    summary = run_study(study, args.out, workers=args.workers, scheduler=args.scheduler,
                        progress=progress_bar(f"{study.name}"))
    if args.json:
        print_json(summary)
    else:
        print(f"{study.name}: {summary['cases']} cases, {summary['cached']} already in {args.out}, "
              f"{summary['computed']} computed ({summary['errors']} error rows) in {summary['elapsed_s']:.1f} s"
              + (" — interrupted, the rows written are kept" if summary["interrupted"] else ""))
    return 130 if summary["interrupted"] else 0


def run_plot(args: argparse.Namespace) -> int:
    from ..studies.engine import read_results
    from ..studies.study_file import StudyError
    from ..model.generators.stewart import StewartDesign
    from ..views.study_plots import (PATH_PARAMETER_LABELS, plot_design_payload_limits, plot_design_study,
                                     plot_line_study, plot_member_study)

    frame = read_results(args.results)
    design = [c for c in frame.columns if c in StewartDesign.RANGES and frame[c].nunique() > 1]
    if "member" in frame.columns:  # a simulate study: the members' runs per case
        plot_member_study(frame, args.out)
    elif "angle_deg" in frame.columns:  # line and arc families: a map over two varying parameters
        varying = [c for c in PATH_PARAMETER_LABELS if c in frame.columns and frame[c].nunique() > 1]
        axes = varying if len(varying) == 2 else ["point_x", "angle_deg"]
        if len(varying) > 2 or frame.duplicated(axes).any():
            raise StudyError(f"{args.results}: a map has one case per cell; {', '.join(varying)} all vary "
                             "(keep all but two fixed)")
        plot_line_study(frame, args.out, title="", x_name=axes[0], y_name=axes[1])
    elif len(design) == 2 and "payload" in frame.columns and frame["payload"].nunique() > 1:
        plot_design_payload_limits(frame, design[0], design[1], args.out)
    elif len(design) == 2:
        plot_design_study(frame, design[0], design[1], args.out)
    else:
        raise StudyError(f"{args.results}: maps are drawn for line studies (point_x × angle_deg), for design "
                         "studies with two design parameters and for simulate studies")
    counts = {"cases": int(len(frame)), "trackable": int((frame["trackable"] == True).sum()),  # noqa: E712
              "untrackable": int((frame["trackable"] == False).sum()),  # noqa: E712
              "errors": int((frame["error"] != "").sum())}
    if args.json:
        print_json(counts | {"figure": os.path.abspath(args.out)})
    else:
        tracked, not_tracked = ("tracked", "not tracked") if "member" in frame.columns else ("trackable", "untrackable")
        print(f"map of {counts['cases']} cases written to {args.out}: {counts['trackable']} {tracked}, "
              f"{counts['untrackable']} {not_tracked}, {counts['errors']} outside the workspace or failed")
    return 0
