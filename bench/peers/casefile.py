"""The case-file and result-file formats shared by the Python peers.

Case file: CSV with a header and one row per case, columns ``COLUMNS`` (SI units,
angle limits in degrees, ``facing`` is +1 or -1). A case is named by its 0-based
row index in the file.

Result file: CSV with columns ``case,foot_off_s,criterion,direction``; the last
three are empty when the passenger keeps balance for the whole ``duration_s``.
"""

import csv
import math

COLUMNS = [
    "mass_kg",
    "com_height_m",
    "inertia_com_kgm2",
    "facing",
    "passive_stiffness_nm_per_rad",
    "passive_damping_nms_per_rad",
    "max_torque_nm",
    "toe_m",
    "heel_m",
    "gain_nm_per_rad",
    "damping_nms_per_rad",
    "delay_s",
    "onset_s",
    "jerk_mps3",
    "peak_mps2",
    "hold_s",
    "duration_s",
    "time_step_s",
    "forward_limit_deg",
    "backward_limit_deg",
]

RESULT_COLUMNS = ["case", "foot_off_s", "criterion", "direction"]

GRAVITY_MPS2 = 9.81


def read_cases(path, limit=None):
    """Reads a case file into a list of dicts of floats (at most ``limit`` rows)."""
    cases = []
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise SystemExit(f"{path}: missing columns {', '.join(missing)}")
        for row in reader:
            if limit is not None and len(cases) >= limit:
                break
            case = {c: float(row[c]) for c in COLUMNS}
            check_case(case, len(cases))
            cases.append(case)
    return cases


def check_case(c, index):
    """Rejects cases the peers cannot run as specified."""
    problems = []
    if c["facing"] not in (1.0, -1.0):
        problems.append("facing must be +1 or -1")
    if not c["jerk_mps3"] > 0:
        problems.append("jerk_mps3 must be > 0")
    if not c["time_step_s"] > 0:
        problems.append("time_step_s must be > 0")
    if not c["delay_s"] > 0:
        problems.append("delay_s must be > 0 (the peers model a delayed controller)")
    elif c["time_step_s"] > c["delay_s"]:
        problems.append("time_step_s must not exceed delay_s")
    if not c["duration_s"] > 0:
        problems.append("duration_s must be > 0")
    if problems:
        raise SystemExit(f"case {index}: " + "; ".join(problems))


def write_results(path, rows):
    """Writes ``(case, foot_off_s or None, criterion, direction)`` rows."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(RESULT_COLUMNS)
        for case, t, crit, direction in rows:
            if t is None or not math.isfinite(t):
                w.writerow([case, "", "", ""])
            else:
                w.writerow([case, f"{t:.12f}", crit, direction])


def read_results(path):
    """Reads a result file into {case: (foot_off_s or None, criterion, direction)}."""
    out = {}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            t = row["foot_off_s"].strip()
            out[int(row["case"])] = (
                float(t) if t else None,
                row["criterion"].strip(),
                row["direction"].strip(),
            )
    return out
