#!/usr/bin/env python3
"""Measures a crowd run with PedPy, the experiments' analysis library, and compares the figures
with crowd's own: the classic density in each <measure area> and the flow across each
<measure line>, within 5%.

    crowd simulate SCENARIO --trajectories t.txt --metrics m.json
    python3 scripts/pedpy_check.py SCENARIO_FILE t.txt m.json

`make pedpy-check` makes a virtual environment with PedPy and runs this on a shipped example.
"""

import json
import pathlib
import sys
import xml.etree.ElementTree as ET

import pedpy

TOLERANCE = 0.05


def points(text):
    return [tuple(float(v) for v in pair.split()) for pair in text.split(",")]


def main(scenario_file, trajectory_file, metrics_file):
    traj = pedpy.load_trajectory_from_txt(trajectory_file=pathlib.Path(trajectory_file))
    crowd = {m["name"]: m for m in json.loads(pathlib.Path(metrics_file).read_text())["measures"]}
    duration = (traj.data.frame.max() - traj.data.frame.min()) / traj.frame_rate
    failures = []
    root = ET.parse(scenario_file).getroot()
    for index, el in enumerate(root.iter("measure")):
        name = el.get("name", f"measure {index + 1}")
        if el.get("area"):
            area = pedpy.MeasurementArea(points(el.get("area")))
            # Frame 0 is the start; crowd measures after each step.
            density = pedpy.compute_classic_density(traj_data=traj, measurement_area=area)
            ours = crowd[name]["density"]
            theirs = density[density.frame > traj.data.frame.min()].density.mean()
            what = "density per m^2"
        else:
            line = pedpy.MeasurementLine(points(el.get("line")))
            nt, _ = pedpy.compute_n_t(traj_data=traj, measurement_line=line)
            ours = crowd[name]["flow"]
            theirs = nt.cumulative_pedestrians.iloc[-1] / duration
            what = "flow per s"
        off = abs(ours - theirs) / max(abs(theirs), 1e-9)
        print(f"{name:<12} {what:<16} crowd {ours:.4f}  PedPy {theirs:.4f}  ({100 * off:.2f}% apart)")
        if off > TOLERANCE:
            failures.append(name)
    if failures:
        print(f"more than {100 * TOLERANCE:.0f}% apart: {', '.join(failures)}")
        return 1
    print(f"crowd and PedPy agree within {100 * TOLERANCE:.0f}%")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
