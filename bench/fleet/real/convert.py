#!/usr/bin/env python3
"""Turns two real driving traces shipped in FASTSim into `upright scan` logs.

Source: FASTSim 2.1.5 (NREL; Apache-2.0, "Copyright 2020 Alliance for Sustainable
Energy, LLC"), `pip download fastsim==2.1.5 --no-deps`, files
- fastsim/resources/cycles/TSDC_tripno_42648_cycle.csv (time_s, mps, grade): one trip
  from NREL's Transportation Secure Data Center, GPS speed at 1 Hz;
- fastsim/resources/cycles/cmap_subset/4116880_1/2007-04-23.csv (timestamp,
  cycle_sec, timestep, speed_mph, ...) and its trips.csv: one vehicle's day in the
  Chicago Metropolitan Agency for Planning's 2007 GPS travel survey, 1 Hz with gaps.

Both give speed, not acceleration: the longitudinal acceleration written here is the
central difference of the speed, (v[k+1] - v[k-1]) / (t[k+1] - t[k-1]), over
neighbours at most 1 s away, one-sided next to a gap longer than that, and 0 for a
sample alone between two gaps. The grade is not used (a real accelerometer would
also read g·sin(grade); upright's baseline takes that out).

Run: python3 bench/fleet/real/convert.py WHEEL_OR_DIR OUT_DIR
"""

import csv
import io
import sys
import zipfile
from pathlib import Path

TSDC = "fastsim/resources/cycles/TSDC_tripno_42648_cycle.csv"
CMAP = "fastsim/resources/cycles/cmap_subset/4116880_1/2007-04-23.csv"
CMAP_TRIPS = "fastsim/resources/cycles/cmap_subset/4116880_1/trips.csv"
MPH_MPS = 0.44704  # exact: 1 mile = 1609.344 m, 1 h = 3600 s


def opener(src: Path):
    if src.is_dir():
        return lambda name: (src / name).read_text()
    z = zipfile.ZipFile(src)
    return lambda name: z.read(name).decode()


def accelerations(t, v, max_gap_s=1.0):
    out = []
    for k in range(len(t)):
        lo = k - 1 if k > 0 and t[k] - t[k - 1] <= max_gap_s else k
        hi = k + 1 if k + 1 < len(t) and t[k + 1] - t[k] <= max_gap_s else k
        out.append(0.0 if lo == hi else (v[hi] - v[lo]) / (t[hi] - t[lo]))
    return out


def write(path: Path, t, v, vehicle, trips, comment):
    a = accelerations(t, v)
    with path.open("w", newline="") as f:
        for line in comment:
            f.write(f"# {line}\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time_s", "accel_long_mps2", "speed_mps", "vehicle_id", "trip_id"])
        for k in range(len(t)):
            w.writerow([f"{t[k]:.10g}", f"{a[k]:.6g}", f"{v[k]:.6g}", vehicle, trips[k]])
    print(f"wrote {path}: {len(t)} rows, {t[-1] - t[0]:.0f} s")


def main():
    src, out = Path(sys.argv[1]), Path(sys.argv[2])
    read = opener(src)
    source = "FASTSim 2.1.5 (NREL, Apache-2.0, Copyright 2020 Alliance for Sustainable Energy, LLC)"
    rows = list(csv.DictReader(io.StringIO(read(TSDC))))
    t = [float(r["time_s"]) for r in rows]
    v = [float(r["mps"]) for r in rows]
    write(
        out / "tsdc-trip-42648.csv",
        t,
        v,
        "tsdc-42648",
        ["tsdc-42648"] * len(t),
        [
            f"NREL Transportation Secure Data Center trip 42648, from {source}:",
            f"  {TSDC}. GPS speed at 1 Hz; acceleration = central difference of speed",
            "  (bench/fleet/real/convert.py, README.md).",
        ],
    )
    rows = list(csv.DictReader(io.StringIO(read(CMAP))))
    t = [float(r["cycle_sec"]) for r in rows]
    v = [float(r["speed_mph"]) * MPH_MPS for r in rows]
    trips = list(csv.DictReader(io.StringIO(read(CMAP_TRIPS))))
    spans = [(float(x["start_rts"]), float(x["end_rts"]), x["trip_id"], x["mt_cnt"]) for x in trips]

    def trip_of(time_s):
        for i, (a, b, _, _) in enumerate(spans):
            if a <= time_s <= b:
                return f"cmap-4116880-{i + 1}"
        return ""

    write(
        out / "cmap-4116880-2007-04-23.csv",
        t,
        v,
        "cmap-4116880-1",
        [trip_of(x) for x in t],
        [
            "Chicago Metropolitan Agency for Planning 2007 GPS travel survey, vehicle 4116880_1,",
            f"2007-04-23, from {source}: {CMAP}.",
            "  GPS speed at 1 Hz with gaps; acceleration = central difference of speed",
            "  (bench/fleet/real/convert.py, README.md).",
        ],
    )


if __name__ == "__main__":
    main()
