#!/usr/bin/env python3
"""`make ray-check`: crowd_ray.py on a local Ray instance of 2 CPUs against one process.

- A recorded plaza run's 120 frames rendered in 4 chunks (the recording handed over through
  the object store) are the same bytes as one `crowd render` of them, and so is the GIF
  joined from the chunks' GIFs; the joined video holds the 120 frames at 30 fps.
- A 6-run bottleneck sweep on Ray writes a CSV of 6 rows, each the metrics of a separate
  `crowd simulate` of that run (all but the time a step took and the threads it ran on).
- A chunk that cannot render is retried, then reported with crowd's reason.
"""

import csv
import json
import os
import shutil
import subprocess
import sys

CROWD = os.path.abspath("target/release/crowd")
OUT = "out/ray-check"
CAMERA = ["--distance", "40", "--height", "22"]


def run(*args, ok=True):
    done = subprocess.run(list(args), capture_output=True, text=True)
    if ok and done.returncode != 0:
        sys.exit(f"{' '.join(args)} failed:\n{done.stdout}\n{done.stderr}")
    return done


def driver(*args, ok=True):
    return run(sys.executable, "python/crowd_ray.py", "--num-cpus", "2", *args, ok=ok)


def check_render():
    recording = f"{OUT}/plaza.crowdrun"
    run(CROWD, "simulate", "plaza", "--bodies", "--seconds", "4.1", "--record", recording)
    run(CROWD, "render", "--replay", recording, "--frames", "0..120", "--out", f"{OUT}/one",
        *CAMERA)
    said = driver("render", recording, "--frames", "0..120", "--chunks", "4", "--ship",
                  "--out", f"{OUT}/ray", "--gif", f"{OUT}/ray.gif", "--video", f"{OUT}/ray.mp4",
                  "--", *CAMERA)
    print(said.stdout, end="")
    for k in range(120):
        name = f"frame_{k:04d}.png"
        with open(f"{OUT}/one/{name}", "rb") as a, open(f"{OUT}/ray/{name}", "rb") as b:
            assert a.read() == b.read(), f"{name}: Ray's chunked frame differs from one render's"
    assert not os.path.exists(f"{OUT}/ray/frame_0120.png")
    with open(f"{OUT}/one/crowd.gif", "rb") as a, open(f"{OUT}/ray.gif", "rb") as b:
        assert a.read() == b.read(), "the GIF joined from the chunks differs from one render's"
    probe = run("ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                "-show_entries", "stream=codec_name,nb_read_frames,r_frame_rate", "-of", "csv=p=0",
                f"{OUT}/ray.mp4").stdout.strip()
    assert probe == "h264,30/1,120", f"the joined video: {probe}"
    print("render      120 frames in 4 chunks on Ray: the same bytes as one render, GIF too; "
          "the video's 120 frames joined")
    failed = driver("render", recording, "--frames", "0..200", "--chunks", "2", "--out",
                    f"{OUT}/past-the-end", ok=False)
    assert failed.returncode != 0, "a chunk past the recording's end was taken"
    assert "chunk 1 (frames 100..200) failed after 2 retries" in failed.stderr, failed.stderr
    assert "has frames 0 to 123" in failed.stderr, failed.stderr
    print("render      a chunk past the recording's end: retried, then reported")


def cells(metrics):
    """A run's metrics JSON as the sweep CSV's columns name them."""
    out = {}
    for key, value in metrics.items():
        if key == "measures":
            for m in value:
                for field, v in m.items():
                    if field not in ("name", "kind"):
                        out[f"{m['name']}.{field}"] = v
        else:
            out[key] = value
    return out


def as_cell(value):
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    return json.dumps(value)


def check_sweep():
    sweep = "scenarios/bottleneck-doors.sweep.xml"
    said = driver("sweep", sweep, "--out", f"{OUT}/sweep", "--", "--threads", "1")
    print(said.stdout, end="")
    with open(f"{OUT}/sweep/sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6, f"{len(rows)} rows"
    assert os.path.getsize(f"{OUT}/sweep/sweep.png") > 10_000
    listed = [json.loads(line) for line in run(CROWD, "sweep", sweep, "--list").stdout.splitlines()]
    for row, listing in zip(rows, listed):
        alone = f"{OUT}/alone-{listing['run']}.json"
        run(CROWD, "simulate", *listing["args"], "--metrics", alone)
        with open(alone) as f:
            expected = cells(json.load(f))
        for column, value in expected.items():
            if column in ("ms_per_step", "device"):
                continue
            assert row[column] == as_cell(value), \
                f"run {listing['name']}: {column} is {row[column]!r} on Ray, {value!r} alone"
    print("sweep       6 runs on Ray: each row the metrics of a separate crowd simulate")


def main():
    shutil.rmtree(OUT, ignore_errors=True)
    os.makedirs(OUT)
    check_render()
    check_sweep()


if __name__ == "__main__":
    main()
