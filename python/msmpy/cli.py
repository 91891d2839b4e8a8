"""Command line: ``msmpy <command> --help``."""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import runpy
import sys
import threading
import time

import numpy as np

from . import _core


def _demo(args: argparse.Namespace) -> int:
    from . import demo

    demo.run(args.out, duration=args.duration, nodes=args.nodes, quiet=args.quiet)
    return 0


def _run(args: argparse.Namespace) -> int:
    from .experiment import run
    from .plots import plot_run, print_summary

    for plugin in args.plugin:  # files that register stages (register_robot, register_controller)
        if not os.path.isfile(plugin):
            raise ValueError(f"--plugin: no file '{plugin}'")
        try:
            runpy.run_path(plugin, run_name="msmpy_plugin")
        except SyntaxError as e:
            raise ValueError(f"--plugin '{plugin}': line {e.lineno}: {e.msg}") from None
        except Exception as e:  # noqa: BLE001 - a plugin's own failure, named with its file
            raise ValueError(f"--plugin '{plugin}' raised {type(e).__name__}: {e}") from None
    if args.view_save:  # refused now, not after the run
        folder = os.path.dirname(os.path.abspath(args.view_save))
        if not os.path.isdir(folder) or not os.access(folder, os.W_OK):
            raise ValueError(f"--view-save '{args.view_save}': no writable folder '{folder}'")
    config = args.config
    if args.set:
        from .sweep import make_config, parse_assignments

        try:
            with open(config) as f:
                base = f.read()
        except OSError as e:
            raise ValueError(f"config: cannot open '{config}': {e.strerror}") from None
        config = make_config(base, {}, parse_assignments(args.set), source=f"{config} with --set")
    with _live_view(args):
        summary = run(config, args.out, quiet=args.quiet, overwrite=args.overwrite)
    if not args.quiet:
        print_summary(summary)
    if summary.get("end_phase", "servo") != "servo":  # ended before the loop: no log to plot
        print(f"msmpy run: {summary['end_reason']} (during {summary['end_phase']}, before servoing)", file=sys.stderr)
    elif not args.no_plot:
        paths = plot_run(args.out)
        if not args.quiet:
            print(f"{'figures':>22}: {', '.join(paths)}")
    return _core.exit_code(summary["converged"], summary["end_reason"])


@contextlib.contextmanager
def _live_view(args: argparse.Namespace):
    """`msmpy run --view / --view-save FILE`: the run streamed to rerun while it runs, by a
    thread that follows the log the run writes (msmpy.view.follow_log)."""
    if not (args.view or args.view_save):
        yield
        return
    from .view import view

    done, errors = threading.Event(), []

    def follow() -> None:
        try:
            view(args.out, args.view_save, args.view, follow=True, finished=done.is_set, since=started)
        except Exception as e:  # the run goes on without its view
            errors.append(e)

    started = time.time()
    thread = threading.Thread(target=follow, name="msmpy-view", daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join(timeout=30)
        for e in errors:
            print(f"msmpy run: the live view stopped: {e}", file=sys.stderr)
        if args.view_save and not errors and not args.quiet:
            print(f"{'rerun recording':>22}: {args.view_save}")


def _plot(args: argparse.Namespace) -> int:
    from .plots import plot_run

    for p in plot_run(args.out_dir):
        print(p)
    return 0


def _shape(args: argparse.Namespace) -> int:
    from .experiment import read_log

    log = read_log(args.run_dir)
    if args.which == "target":
        points = log["target"][-1]
    else:  # the first or last period whose measurement is complete
        seen = np.flatnonzero(np.all(np.isfinite(log["measurement"]), axis=(1, 2)))
        if len(seen) == 0:
            raise ValueError(f"'{args.run_dir}': no period with every point measured")
        points = log["measurement"][seen[0] if args.which == "initial" else seen[-1]]
    _core.write_points(points, args.out)
    print(f"{len(points)} points ({args.which}) written to {args.out}")
    return 0


def _replay(args: argparse.Namespace) -> int:
    from .replay import replay

    paths = replay(args.run_dir, args.out, args.fps, args.format)
    print(f"{paths['frames']} frames written to {paths['animation']}; stills {paths['first']}, {paths['last']}")
    return 0


def _view(args: argparse.Namespace) -> int:
    from .view import view

    save = view(args.run_dir, args.save, args.spawn, follow=args.follow, timeout=args.timeout)
    if save:
        print(f"rerun recording written to {save} (open it: rerun {save})")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from .sweep import run_sweep

    df = run_sweep(args.sweep, args.out, args.workers, args.scheduler, args.quiet)
    failed, converged = int((df["error"] != "").sum()), int(df["converged"].fillna(False).astype(bool).sum())
    if not args.quiet:
        print(f"{len(df)} runs, {converged} converged, {failed} failed; results.csv/.parquet and sweep.png written")
    # As a run's: 0 something converged, 1 nothing did, 3 a run failed (its error in results.csv).
    if failed:
        print(f"msmpy sweep: {failed} of {len(df)} runs failed (results.csv's error column says why)", file=sys.stderr)
        return 3
    if converged == 0:
        print(f"msmpy sweep: none of the {len(df)} runs converged", file=sys.stderr)
        return 1
    return 0


def _study(args: argparse.Namespace) -> int:
    from .study import DEFAULT_SEEDS, run_study
    from .sweep import parse_assignments

    if args.name == "robustness":
        from . import zoo

        controllers = tuple(args.controllers.split(",")) if args.controllers else zoo.CONTROLLERS
        if args.collect:
            out = args.out or "out/robustness"
            rows = zoo.collect(
                out,
                worlds=args.worlds,
                controllers=controllers,
                pa_settings=parse_assignments(args.set),
                first=args.first_world,
                world_settings=parse_assignments(args.world_set),
            )
            if rows.empty:
                raise ValueError(f"--collect: no run of this study has finished under {out}/runs")
            table = zoo.write_table(rows, out)
            print(table.to_string(index=False))
            return 0
        table = zoo.run(
            args.out or "out/robustness",
            args.worlds,
            args.workers,
            args.scheduler,
            controllers,
            parse_assignments(args.set),
            args.quiet,
            args.first_world,
            parse_assignments(args.world_set),
        )
        if not args.quiet:
            print(table.to_string(index=False))
        return 0
    seeds = args.seeds if args.seeds is not None else DEFAULT_SEEDS[args.name]
    table = run_study(
        args.name,
        args.out or f"out/{args.name}",
        seeds,
        workers=args.workers,
        scheduler=args.scheduler,
        quick=args.quick,
        quiet=args.quiet,
        examples=args.examples,
        extra=parse_assignments(args.set),
        cells=args.cells,
        controllers=tuple(args.controllers.split(",")) if args.controllers else None,
    )
    if not args.quiet:
        print(table.to_string(index=False))
    # As a sweep's: 3 when a run failed (its error in results.csv), whatever the others did.
    failed, runs = int(table["failed_runs"].sum()), int(table["runs"].sum())
    if failed:
        cells = ", ".join(sorted(set(table.loc[table["failed_runs"] > 0, "cell"])))
        out = args.out or f"out/{args.name}"
        print(
            f"msmpy study {args.name}: {failed} of {runs} runs failed, in {cells} ({out}/results.csv's error column says why)",
            file=sys.stderr,
        )
        return 3
    return 0


def _plot_estimate(args: argparse.Namespace) -> int:
    from .plots import plot_estimates

    print(plot_estimates(args.csv, args.out, args.axis))
    return 0


def _info(args: argparse.Namespace) -> int:
    from . import _core, __version__

    print(f"msmpy {__version__}; {_core.build_info()}")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    from . import calibration

    if not hasattr(_core, "capture_calibration"):
        raise ValueError("msmpy was built without ViSP: no calibration")
    if args.rig is None and not args.driver:
        raise ValueError("--driver: the arm's driver is needed (or --rig K for a camera rig)")
    driver = calibration.load_object(args.driver, "--driver") if args.rig is None else None
    if args.sensor == "realsense":
        from .realsense import RealSenseSensor

        sensor = RealSenseSensor()
    else:
        sensor = calibration.load_object(args.sensor, "--sensor")
    target = None if args.tag is None else _core.TagTarget(id=args.tag, size=args.tag_size, side=1.5 * args.tag_size)
    if driver is None:  # a camera rig: no arm
        fit = calibration.capture_rig(
            sensor, poses=args.poses, cameras=(args.camera, args.rig), target=target, out=args.out
        )
        print(
            f"camera {args.rig} in camera {args.camera}'s frame written to {args.out}; residuals rms "
            f"{1e3 * fit.rms_position:.3f} mm, {np.degrees(fit.rms_rotation):.4f} deg"
        )
        return 0
    options = _core.CaptureOptions(
        camera=args.camera, settle=args.settle, max_joint_speed=args.max_joint_speed, gain=args.gain
    )
    session = calibration.capture(
        driver, sensor, args.model, poses=args.poses, seed=args.seed, target=target, options=options, out=args.out
    )
    for why in session.skipped:
        print(f"msmpy calibrate: left out {why}", file=sys.stderr)
    print(f"{len(session.fMe)} pairs written to {args.out} ({session.seconds:.1f} s of arm motion)")
    if args.fit:
        fit = _core.calibrate_eye_to_hand(session.fMe, session.cMo)
        _core.write_transform(fit.cMf, args.fit, f"cMf from {len(session.fMe)} pairs of {args.out} (msmpy calibrate)")
        print(
            f"cMf written to {args.fit}; residuals rms {1e3 * fit.rms_position:.3f} mm, "
            f"{np.degrees(fit.rms_rotation):.4f} deg; outliers {list(fit.outliers)}"
        )
    return 0


def _positive(kind):
    """An argparse type: a finite number of `kind` above 0 (argparse names the option)."""
    what = "a whole number > 0" if kind is int else "a number > 0"

    def parse(text: str):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got '{text}'") from None
        if not (v > 0 and math.isfinite(v)):
            raise argparse.ArgumentTypeError(f"expected {what}, got '{text}'")
        return v

    return parse


def _command(sub, func, name, **kwargs):
    """A subcommand NAME of `sub` that runs func(args)."""
    p = sub.add_parser(name, **kwargs)
    p.set_defaults(func=func)
    return p


def _key_values(p, flag, help):
    """A repeatable KEY=VALUE option."""
    p.add_argument(flag, action="append", metavar="KEY=VALUE", default=[], help=help)


def _pool_options(p):
    """Where the runs of a sweep or a study go."""
    p.add_argument("--workers", type=_positive(int), help="local processes (default: all cores)")
    p.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port)")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="msmpy",
        description="Shape servoing of soft objects with a mass-spring model.",
        epilog="exit status: 0 converged, 1 not converged, 2 bad input (one line naming it), 3 a fault during the run, "
        "130 / 143 interrupted by SIGINT / SIGTERM",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = _command(
        sub,
        _demo,
        "demo",
        help="run the simulated demonstration, print a summary, write a plot",
        description="Deforms the thesis's sparse block with three tools and checks the model's "
        "one-period prediction A u + b every period (writes summary.json, log.csv, demo.png).",
    )
    p.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    p.add_argument("--duration", type=float, default=2.0, help="simulated time in s (default: 2)")
    p.add_argument("--nodes", type=int, default=1542, help="approximate node count of the block (default: 1542)")
    p.add_argument("--quiet", action="store_true", help="print nothing")
    p = _command(
        sub,
        _run,
        "run",
        help="run a cell experiment from a YAML config",
        description="Runs CONFIG with the C++ engine (as msm_cell does), writes OUT/log.h5, "
        "summary.json, config.yaml and the figures; exit status 0 if it converged, 1 if not.",
    )
    p.add_argument("config", help="YAML config (see examples/)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--quiet", action="store_true", help="no progress, no summary")
    p.add_argument("--no-plot", action="store_true", help="do not write the figures")
    _key_values(
        p,
        "--set",
        "override a config key, e.g. --set controller.rho=40 (repeatable; VALUE is YAML)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the run in a non-empty OUT folder (its files are removed once the new cell is built)",
    )
    p.add_argument(
        "--plugin",
        action="append",
        default=[],
        metavar="FILE.py",
        help="a Python file run first, to register stages the config names (msmpy.register_robot, "
        "msmpy.register_controller); repeatable",
    )
    p.add_argument("--view", action="store_true", help="open a rerun viewer and stream the run to it live")
    p.add_argument("--view-save", metavar="FILE.rrd", help="write the live stream to a rerun recording as well")
    p = _command(
        sub,
        _plot,
        "plot",
        help="write the figures of a run folder",
        description="Reads OUT_DIR/log.h5 and writes error.png, axes.png, points.png and twin.png there.",
    )
    p.add_argument("out_dir")
    p = _command(
        sub,
        _plot_estimate,
        "plot-estimate",
        help="plot msm_estimate's CSV files as Figs. 4.2-4.3 (K along the steps)",
        description="Plots K (kx by default) of each CSV along the steps of both passes.",
    )
    p.add_argument("csv", nargs="+")
    p.add_argument("--out", required=True, help="the PNG to write")
    p.add_argument("--axis", choices=["kx", "ky", "kz"], default="kx")
    p = _command(
        sub,
        _shape,
        "shape",
        help="write a run's target, first or last measured points as a points file "
        "(x y z per line), a desired shape for target.mode file",
    )
    p.add_argument("run_dir", help="a run folder (its log.h5)")
    p.add_argument("out", help="the points file to write (.xyz)")
    p.add_argument(
        "--which",
        choices=["target", "initial", "final"],
        default="final",
        help="the target, or the first / last period's measured points (default final)",
    )
    p = _command(
        sub,
        _replay,
        "replay",
        help="write an animation of a run (MP4 with ffmpeg, else GIF) and stills of its first and last frames",
        description="The object's surface, the arms as link chains with their sticks, the tools, the "
        "features and their targets at every node snapshot of RUN_DIR/log.h5 "
        "(run.log_nodes_every), with the error curve beside it. Writes RUN_DIR/replay.mp4 "
        "or .gif, replay_first.png and replay_last.png.",
    )
    p.add_argument("run_dir", help="a run folder (its log.h5)")
    p.add_argument("--out", help="the animation file (default RUN_DIR/replay.mp4, or .gif without ffmpeg)")
    p.add_argument("--format", choices=["mp4", "gif"], help="default: mp4 where ffmpeg is installed, else gif")
    p.add_argument("--fps", type=_positive(float), help="frames per second (default: the run's own pace, at most 30)")
    p = _command(
        sub,
        _view,
        "view",
        help="show a run in the rerun viewer, or write it as a rerun recording (.rrd)",
        description="The measured and true feature points, the targets, the tools, the arms, the "
        "object's surface nodes (run.log_nodes_every) and the error curves of "
        "RUN_DIR/log.h5 on rerun's timeline 'time'.",
    )
    p.add_argument("run_dir", help="a run folder (its log.h5)")
    p.add_argument("--save", help="write the recording to this .rrd file")
    p.add_argument("--spawn", action="store_true", help="open a rerun viewer and stream the run to it")
    p.add_argument(
        "--follow",
        action="store_true",
        help="the run is going (or about to start, e.g. msm_cell in another shell): stream its periods "
        "as they are logged, until it ends",
    )
    p.add_argument("--timeout", type=float, default=30.0, help="--follow: seconds to wait for the log (default 30)")
    p = _command(
        sub,
        _sweep,
        "sweep",
        help="run a parameter sweep (grid or random) over cell configs",
        description="Runs every configuration of SWEEP (see msmpy.sweep for the format) on a local "
        "process pool or a Dask cluster; resumable; writes results.csv, results.parquet "
        "and sweep.png.",
    )
    p.add_argument("sweep", help="sweep YAML file")
    p.add_argument("--out", help="output folder (default: the sweep's out key, else out/sweeps/<name>)")
    _pool_options(p)
    p.add_argument("--quiet", action="store_true")
    p = _command(
        sub,
        _study,
        "study",
        help="run a recorded study (comparison: PA against the baselines; far_tools)",
        description="comparison: the thesis's comparison cells (Figs. 3.18-3.23, Table 4.1) for the "
        "PA and the baselines; far_tools: the Fig. 3.23 cell with the tools moved from "
        "near to far, at 30 ms and, for the PA, with a 60 ms period or prediction; arms: the "
        "chapter-4 experiments with the Viper arms and with kinematic tools; perception: Table 4.1 "
        "and Fig. 4.15 on markers, on clouds and on the RGB-D cameras' images; robustness: "
        "the zoo of FEM worlds no setting was tuned on (materials, shapes, meshes, grasps, "
        "tools, features, targets), the PA as configs leave it against Broyden and the "
        "nearest-tool P law (--set applies to the model-based controllers only: the PA, mpc). SEEDS "
        "seeds each (noise and 2 mm placement jitter); resumable; writes NAME.md/.csv, "
        "results.parquet/.csv and one figure per cell.",
    )
    p.add_argument("name", choices=["comparison", "far_tools", "arms", "perception", "robustness"])
    p.add_argument("--worlds", type=_positive(int), default=72, help="robustness: worlds drawn (default 72)")
    p.add_argument("--first-world", type=int, default=0, help="robustness: index of the first world (default 0)")
    p.add_argument(
        "--controllers",
        help="only these controllers, comma-separated (robustness: default "
        "pa,broyden,nearest_p; the others: each cell's own)",
    )
    p.add_argument("--collect", action="store_true", help="robustness: tabulate the runs finished so far, run nothing")
    p.add_argument("--out", help="output folder (default: out/NAME)")
    p.add_argument(
        "--seeds",
        type=_positive(int),
        help="seeds per cell and controller (default: 20 for comparison, 5 for "
        "far_tools, 3 for arms, 2 for perception)",
    )
    _pool_options(p)
    p.add_argument("--quick", action="store_true", help="small meshes and short runs (a smoke test)")
    p.add_argument("--examples", default="examples", help="folder of the example configs (default: examples)")
    _key_values(
        p,
        "--set",
        "set a config key in every run, e.g. --set safety.keep_direction=false (repeatable)",
    )
    _key_values(
        p,
        "--world-set",
        "robustness: set a config key in every run of every controller (the baselines' too), e.g. "
        "--world-set target.min_displacement=0.005 (repeatable)",
    )
    p.add_argument(
        "--cells",
        help="only the cells matching these comma-separated shell patterns, e.g. "
        "'*_rgbd,*_markers_default' (not robustness)",
    )
    p.add_argument("--quiet", action="store_true")
    p = _command(
        sub,
        _calibrate,
        "calibrate",
        help="capture an eye-to-hand calibration session on a real arm and camera (or a camera rig's)",
        description="Drives the arm (a driver from --driver) through joint poses about where it stands, measures "
        "the four-dot target (or the AprilTag --tag) on its effector in the camera's colour frames (--sensor) and "
        "writes the pairs "
        "msm_calibrate reads; --fit also writes cMf (robots.arms[i].base_file). docs/robot_cell.md.",
    )
    p.add_argument("--driver", metavar="FILE.py:NAME", help="a factory of the arm's msmpy.ArmDriver")
    p.add_argument(
        "--rig",
        type=int,
        metavar="K",
        help="instead: camera K's pose in camera --camera's frame, from the target moved before both (writes --out)",
    )
    p.add_argument(
        "--sensor", default="realsense", metavar="realsense|FILE.py:NAME", help="the camera (default: realsense)"
    )
    p.add_argument("--model", default="viper850", choices=["viper850", "viper650"], help="the arm's kinematics")
    p.add_argument(
        "--tag", type=int, metavar="ID", help="the target is AprilTag ID of tag36h11 (default: the four dots)"
    )
    p.add_argument("--tag-size", type=float, default=0.08, help="m, its black square's side (default: 0.08)")
    p.add_argument("--poses", type=int, default=20, help="joint poses drawn about the arm's joints (default: 20)")
    p.add_argument("--seed", type=int, default=1, help="their draw (default: 1)")
    p.add_argument("--camera", type=int, default=0, help="which of the sensor's frames sees the target (default: 0)")
    p.add_argument("--settle", type=float, default=0.5, help="s held still before each frame (default: 0.5)")
    p.add_argument("--max-joint-speed", type=float, default=0.2, help="rad/s, the fastest joint (default: 0.2)")
    p.add_argument("--gain", type=float, default=2.0, help="1/s, joint velocity per joint error (default: 2)")
    p.add_argument("--out", required=True, help="the pairs file")
    p.add_argument("--fit", metavar="cMf.txt", help="also fit and write the arm's base in the camera frame")
    p = _command(
        sub,
        lambda args: print(_core.config_reference(), end="") or 0,
        "config-reference",
        help="print the reference of every config key (docs/config.md)",
    )
    p = _command(sub, _info, "info", help="print the version and the compiled components")
    args = parser.parse_args(argv)
    from .sweep import SweepInterrupted

    try:
        return args.func(args)
    except ValueError as e:  # bad input, before anything ran
        print(f"msmpy {args.command}: error: {e}", file=sys.stderr)
        return 2
    except SweepInterrupted as e:
        print(f"msmpy {args.command}: {e}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print(f"msmpy {args.command}: interrupted", file=sys.stderr)
        return 130
    except (RuntimeError, OSError) as e:  # a fault while running
        print(f"msmpy {args.command}: error: {e}", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
