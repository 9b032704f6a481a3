#!/usr/bin/env python3
"""crowd on a Ray cluster: a recorded run's frames rendered in chunks, one Ray task a chunk,
and a sweep's runs, one Ray task a run. Every task calls the `crowd` binary, so a node needs
what `crowd` needs (a Vulkan driver for renders; nothing for sweeps) and the repository's data
at the same path (see docs/ray.md).

    python/crowd_ray.py render out/plaza.crowdrun --frames 0..600 --chunks 8 --out out/ray \
        --video out/ray/plaza.mp4 -- --distance 40 --height 22
    python/crowd_ray.py sweep scenarios/bottleneck-doors.sweep.xml --out out/ray-sweep

Without --address a local Ray instance is started with --num-cpus CPUs; `--address auto`
joins the cluster `ray start` made on this machine (or give the head's address).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import ray

# A task that fails (a node lost, a crowd that exits non-zero) is run again this many times
# before the driver gives up and says which task failed and why.
RETRIES = 2


class TaskFailed(Exception):
    """A crowd command that exited non-zero: its arguments and what it printed."""


def run_crowd(crowd, cwd, args):
    """Runs `crowd ARGS` in `cwd`; returns its stdout, or raises TaskFailed with its stderr."""
    done = subprocess.run([crowd, *args], cwd=cwd, capture_output=True, text=True)
    if done.returncode != 0:
        raise TaskFailed(
            f"crowd {' '.join(args)} exited with {done.returncode} on {os.uname().nodename}:\n"
            f"{done.stderr.strip()}"
        )
    return done.stdout


@ray.remote(num_cpus=1, max_retries=RETRIES, retry_exceptions=True)
def render_chunk(crowd, cwd, recording, first, end, outputs, render_args, shipped):
    """Frames first..end of a recording: as PNG bytes in order (if "frames" is in `outputs`),
    and as this chunk's part of the GIF and the video (if "gif", "video"); and what the task
    spent."""
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="crowd-chunk-") as scratch:
        if shipped is not None:
            # The recording came through the object store: this node need not have it.
            recording = os.path.join(scratch, "run.crowdrun")
            with open(recording, "wb") as f:
                f.write(shipped)
        out = os.path.join(scratch, "frames")
        gif, video = os.path.join(scratch, "part.gif"), os.path.join(scratch, "part.mp4")
        args = ["render", "--replay", recording, "--frames", f"{first}..{end}", "--out", out]
        args += ["--gif", gif] if "gif" in outputs else ["--no-gif"]
        args += ["--video", video] if "video" in outputs else []
        args += [] if "frames" in outputs else ["--no-frames"]
        said = run_crowd(crowd, cwd, [*args, *render_args])

        def read(path):
            with open(path, "rb") as f:
                return f.read()

        result = {
            "first": first,
            "end": end,
            "frames": [read(os.path.join(out, f"frame_{k:04d}.png")) for k in range(end - first)]
            if "frames" in outputs else [],
            "gif": read(gif) if "gif" in outputs else None,
            "video": read(video) if "video" in outputs else None,
        }
    lead_in = next((line for line in said.splitlines() if line.startswith("lead-in")), "")
    result.update(seconds=time.monotonic() - started, node=os.uname().nodename, lead_in=lead_in)
    return result


@ray.remote(num_cpus=1, max_retries=RETRIES, retry_exceptions=True)
def sweep_run(crowd, cwd, run, extra):
    """One run of a sweep: its metrics JSON text."""
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="crowd-run-") as scratch:
        metrics = os.path.join(scratch, "metrics.json")
        run_crowd(crowd, cwd, ["simulate", *run["args"], *extra, "--metrics", metrics])
        with open(metrics) as f:
            text = f.read()
    return {"run": run["run"], "metrics": text, "seconds": time.monotonic() - started,
            "node": os.uname().nodename}


def frame_range(text):
    first, sep, end = text.partition("..")
    try:
        first, end = int(first), int(end)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not FIRST..END (e.g. 0..600)")
    if not sep or end <= first or first < 0:
        raise argparse.ArgumentTypeError(f"'{text}' holds no frame: END must be above FIRST")
    return first, end


def chunks(first, end, count):
    """`count` ranges as equal as can be, in order, covering first..end."""
    total = end - first
    count = max(1, min(count, total))
    bounds = [first + total * k // count for k in range(count + 1)]
    return list(zip(bounds[:-1], bounds[1:]))


def gather(tasks, describe):
    """The results of `tasks` in order; a task that failed after its retries ends the driver
    with its reason."""
    results = []
    for k, task in enumerate(tasks):
        try:
            results.append(ray.get(task))
        except Exception as e:  # Ray wraps the task's exception; its text holds the reason.
            cause = e.cause if isinstance(e, ray.exceptions.RayTaskError) else e
            sys.exit(f"error: {describe(k)} failed after {RETRIES} retries: {cause}")
    return results


def render(args, crowd, cwd):
    if not os.path.isfile(args.recording):
        sys.exit(f"error: {args.recording}: no such recording; make one with "
                 "`crowd simulate SCENARIO --bodies --record FILE`")
    first, end = args.frames
    ranges = chunks(first, end, args.chunks)
    outputs = ({"frames"} if not args.no_frames else set()) | \
        ({"gif"} if args.gif else set()) | ({"video"} if args.video else set())
    if not outputs:
        sys.exit("error: --no-frames without --gif or --video leaves nothing to write")
    shipped = None
    if args.ship:
        with open(args.recording, "rb") as f:
            shipped = ray.put(f.read())
    recording = os.path.abspath(args.recording)
    started = time.monotonic()
    tasks = [render_chunk.remote(crowd, cwd, recording, a, b, outputs, args.render_args, shipped)
             for a, b in ranges]
    results = gather(tasks, lambda k: f"chunk {k} (frames {ranges[k][0]}..{ranges[k][1]})")
    rendered = time.monotonic() - started
    print(f"{'chunk':>5}  {'frames':>11}  {'node':<16}  {'seconds':>7}  lead-in")
    for k, r in enumerate(results):
        lead = r["lead_in"].split("(")[-1].split(";")[0] if r["lead_in"] else "-"
        print(f"{k:>5}  {r['first']:>5}..{r['end']:<5}  {r['node'][:16]:<16}  "
              f"{r['seconds']:>7.2f}  {lead}")
    assemble_started = time.monotonic()
    os.makedirs(args.out, exist_ok=True)
    if "frames" in outputs:
        # Numbered from the range's first, as one render of the range numbers them; a longer
        # earlier sequence's frames go.
        for name in os.listdir(args.out):
            if name.startswith("frame_") and name.endswith(".png"):
                os.remove(os.path.join(args.out, name))
        for result in results:
            for k, png in enumerate(result["frames"]):
                index = result["first"] - first + k
                with open(os.path.join(args.out, f"frame_{index:04d}.png"), "wb") as f:
                    f.write(png)
    with tempfile.TemporaryDirectory(prefix="crowd-parts-") as parts:
        for kind, path in (("gif", args.gif), ("video", args.video)):
            if kind not in outputs:
                continue
            files = []
            for k, result in enumerate(results):
                files.append(os.path.join(parts, f"part-{k:04d}.{os.path.splitext(path)[1][1:]}"))
                with open(files[-1], "wb") as f:
                    f.write(result[kind])
            sys.stdout.write(run_crowd(crowd, cwd, ["join", *files, "--out",
                                                    os.path.abspath(path)]))
    assembled = time.monotonic() - assemble_started
    busy = sum(r["seconds"] for r in results)
    print(f"ray         {end - first} frames in {len(ranges)} chunks: rendered in {rendered:.2f} s "
          f"(tasks busy {busy:.2f} s in all), written and joined in {assembled:.2f} s, "
          f"{rendered + assembled:.2f} s in all")


def sweep(args, crowd, cwd):
    listed = run_crowd(crowd, cwd, ["sweep", args.sweep, "--list"])
    runs = [json.loads(line) for line in listed.splitlines() if line.strip()]
    started = time.monotonic()
    tasks = [sweep_run.remote(crowd, cwd, run, args.simulate_args) for run in runs]
    results = gather(tasks, lambda k: f"run {runs[k]['run']} ({runs[k]['name']})")
    ran = time.monotonic() - started
    out = os.path.abspath(args.out)
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    for run, result in zip(runs, results):
        with open(os.path.join(out, run["metrics"]), "w") as f:
            f.write(result["metrics"])
        print(f"run {run['run']:>4}  {run['name']:<40}  {result['node'][:16]:<16}  "
              f"{result['seconds']:.2f} s")
    sys.stdout.write(run_crowd(crowd, cwd, ["sweep", os.path.abspath(args.sweep), "--out", out,
                                            "--gather"]))
    print(f"ray         {len(runs)} runs in {ran:.2f} s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--crowd", default="target/release/crowd",
                        help="the crowd binary, at the same path on every node")
    parser.add_argument("--address", help="a Ray cluster to join ('auto': the one on this "
                        "machine); without it a local instance is started")
    parser.add_argument("--num-cpus", type=int, default=os.cpu_count(),
                        help="CPUs of the local instance (tasks at once)")
    commands = parser.add_subparsers(dest="command", required=True)
    r = commands.add_parser("render", help="render a recorded run's frames in chunks")
    r.add_argument("recording")
    r.add_argument("--frames", type=frame_range, required=True, help="FIRST..END")
    r.add_argument("--chunks", type=int, default=4, help="tasks the frames are split into")
    r.add_argument("--out", default="out/ray", help="folder for frame_NNNN.png")
    r.add_argument("--gif", help="animated GIF to write: each chunk's, joined")
    r.add_argument("--video", help="MP4 video to write: each chunk's, joined")
    r.add_argument("--no-frames", action="store_true", help="bring back no PNG frames")
    r.add_argument("--ship", action="store_true",
                   help="hand the recording to the tasks through Ray's object store, for "
                   "nodes that do not share this file system")
    s = commands.add_parser("sweep", help="run a sweep file's runs")
    s.add_argument("sweep")
    s.add_argument("--out", default="out/ray-sweep")
    # What follows `--` goes to every task's crowd render (camera, size) or crowd simulate.
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    args = parser.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    args.render_args = args.simulate_args = extra
    if args.command == "render" and args.chunks < 1:
        sys.exit("error: --chunks must be 1 or more")
    crowd = os.path.abspath(shutil.which(args.crowd) or args.crowd)
    if not os.access(crowd, os.X_OK):
        sys.exit(f"error: {args.crowd}: no crowd binary there; build it (cargo build --release) "
                 "or give --crowd")
    cwd = os.getcwd()
    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(num_cpus=args.num_cpus, include_dashboard=False)
    try:
        (render if args.command == "render" else sweep)(args, crowd, cwd)
    finally:
        ray.shutdown()


if __name__ == "__main__":
    main()
