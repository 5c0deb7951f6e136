"""The package gives the command's rows, bit for bit."""

import json

import numpy as np
import pandas as pd

import upright
from conftest import _bits, assert_same_rows, read_csv, run_cli


def test_sweep_rows_are_the_cli_rows(cli, tmp_path):
    out = tmp_path / "sweep.csv"
    vary = {
        "profile.peak_mps2": "-0.5:-3:6",
        "passenger.facing": "forward,backward",
        # 0.07 s is above the 0.06 s delay: those cases are invalid, with a message.
        "time_step_s": "0.005,0.07",
        "controller.delay_s": "0.06,0.1",
    }
    args = [a for k, v in vary.items() for a in ("--vary", f"{k}={v}")]
    run_cli(cli, "sweep", *args, "--output", out)
    df = upright.sweep(vary=vary)
    assert (df["outcome"] == "invalid").any() and (df["outcome"] == "lost-balance").any()
    assert_same_rows(out, df)


def test_sweep_through_the_resolver_is_the_cli(cli, tmp_path):
    # passenger.mass_kg rescales the defaults: every case goes through the resolver.
    out = tmp_path / "sweep.csv"
    run_cli(
        cli, "sweep", "--set", "passenger.facing=backward", "--vary", "passenger.mass_kg=50,70,90",
        "--vary", "profile.jerk_mps3=1:9:3", "--output", out,
    )
    df = upright.sweep(
        vary={"passenger.mass_kg": [50, 70, 90], "profile.jerk_mps3": "1:9:3"},
        passenger__facing="backward",
    )
    assert_same_rows(out, df)


def test_population_rows_and_summary_are_the_cli(cli, tmp_path):
    out, summary = tmp_path / "people.csv", tmp_path / "summary.csv"
    run_cli(
        cli, "population", "--n", "3000", "--seed", "7", "--set", "profile.name=bus-accel-1.5",
        "--output", out, "--summary", summary,
    )
    df = upright.population(n=3000, seed=7, profile__name="bus-accel-1.5")
    assert_same_rows(out, df)
    assert_same_rows(summary, upright.summarize(df))


def test_population_of_a_file_with_groups_is_the_cli(cli, repo, tmp_path):
    scenario = repo / "scenarios" / "female-backward-braking.toml"
    out = tmp_path / "people.csv"
    run_cli(
        cli, "population", scenario, "--n", "1000", "--seed", "3", "--group", "female-60+",
        "--group", "male-60+", "--output", out,
    )
    df = upright.population(scenario, n=1000, seed=3, groups=["female-60+", "male-60+"])
    assert_same_rows(out, df)


def test_envelope_is_the_cli(cli, tmp_path):
    out = tmp_path / "envelope.csv"
    run_cli(cli, "envelope", "--jerk", "1:12:3", "--output", out)
    assert_same_rows(out, upright.envelope(jerk="1:12:3"))
    out = tmp_path / "envelope-population.csv"
    run_cli(
        cli, "envelope", "--jerk", "2:4:2", "--population", "0.9", "--n", "40", "--seed", "2",
        "--output", out,
    )
    assert_same_rows(out, upright.envelope(jerk="2:4:2", population=0.9, n=40, seed=2))


def test_simulate_to_dict_is_the_cli_json(cli, tmp_path):
    want = json.loads(run_cli(cli, "simulate", "--json", "--set", "passenger.facing=backward").stdout)
    got = upright.simulate(passenger__facing="backward").to_dict()
    assert got == want


def test_a_sampled_profile_is_the_cli_profile_csv(cli, tmp_path):
    t = np.linspace(0.0, 4.0, 401)
    a = np.where((t > 0.5) & (t < 2.5), -1.7 * np.sin(np.pi * (t - 0.5) / 2.0), 0.0)
    log = tmp_path / "log.csv"
    log.write_text("time_s,accel_mps2\n" + "".join(f"{x!r},{y!r}\n" for x, y in zip(t.tolist(), a.tolist())))
    traj = tmp_path / "run.csv"
    want = json.loads(run_cli(cli, "simulate", "--json", "--profile-csv", log, "--trajectory", traj).stdout)
    for profile in [(t, a), pd.Series(a, index=t)]:
        r = upright.simulate(profile=profile)
        assert _bits(r.foot_off_s) == _bits(want["foot_off_s"])
        assert r.scenario["profile"] == want["resolved_scenario"]["profile"]
        assert_same_rows(traj, r.trajectory)


def test_calibrate_is_the_cli(cli, repo):
    dataset = repo / "data" / "calibration" / "default.toml"
    fit = "controller.delay_s=0.05:0.2"
    want = json.loads(run_cli(cli, "calibrate", dataset, "--fit", fit, "--json").stdout)
    got = upright.calibrate(dataset, [fit])
    assert got.values == want["values"]
    assert got.objective == want["objective"]
    assert got.evaluations == want["evaluations"]
    assert list(got.cases["predicted"]) == [c["predicted"] for c in want["cases"]]
