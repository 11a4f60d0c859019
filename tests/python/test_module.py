"""The Python module against the command line: for the same input, the same JSON fields (the
same builder, so equal to the printed digits), the same history, the same error messages."""

import inspect

import numpy as np
import pytest

import stallflutter as sf
from conftest import case_path

LCO = case_path("stall-flutter-lco.toml")
STRIP = case_path("stall-flutter-strip.toml")

# The fields that measure the run rather than describe it.
UNREPEATABLE = {"wall_time_s"}


def without_timing(fields: dict) -> dict:
    return {k: v for k, v in fields.items() if k not in UNREPEATABLE}


def test_simulate_gives_the_command_lines_json_fields_and_history(cli, tmp_path):
    csv = tmp_path / "history.csv"
    expected = cli.json("simulate", LCO, "--speed", "12", "--out", str(csv))
    run = sf.simulate(sf.load_case(LCO), 12.0)
    assert expected["outcome"] == "limit_cycle"  # the case's documented cycle: every field exists
    assert without_timing(run.to_dict()) == without_timing(expected)
    assert run.outcome == expected["outcome"] and run.frequency_hz == expected["frequency_hz"]

    header = csv.read_text().splitlines()[0].split(",")
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert list(run.history) == header
    for k, name in enumerate(header):
        assert run.history[name].dtype == np.float64 and run.history[name].shape == (table.shape[0],)
        # The CSV has 12 significant digits: a relative rounding of at most 5e-12.
        np.testing.assert_allclose(run.history[name], table[:, k], rtol=1e-11, atol=0.0, err_msg=name)


def test_simulate_takes_the_command_lines_options(cli):
    expected = cli.json("simulate", LCO, "--speed", "8", "--duration", "0.5", "--no-early-stop",
                        "--integrator", "dopri5")
    run = sf.simulate(sf.load_case(LCO), 8.0, duration_s=0.5, no_early_stop=True, integrator="dopri5",
                      history=False)
    assert without_timing(run.to_dict()) == without_timing(expected)
    assert all(column.size == 0 for column in run.history.values())


def test_simulate_defaults_to_the_cases_speed(cli):
    case = sf.load_case(LCO)
    assert case.speed_m_s == 12.0
    assert sf.simulate(case, history=False).speed_m_s == cli.json("simulate", LCO)["speed_m_s"]


def test_simulate_runs_a_strip_theory_case_as_the_command_does(cli):
    expected = cli.json("simulate", STRIP, "--duration", "0.3")
    case = sf.load_case(STRIP)
    assert case.strip_theory
    run = sf.simulate(case, duration_s=0.3)
    assert without_timing(run.to_dict()) == without_timing(expected)
    assert run.strip_modes == expected["strip_modes"] and run.history["t_s"].size > 0


@pytest.mark.parametrize("name", ["stall-flutter-lco.toml", "stall-flutter-strip.toml", "goland-wing.toml"])
def test_linear_gives_the_command_lines_json_fields(cli, name):
    assert sf.linear(sf.load_case(case_path(name))).to_dict() == cli.json("linear", case_path(name))


def test_linear_takes_a_speed_range_as_a_pair_or_as_text(cli):
    expected = cli.json("linear", LCO, "--speed-range", "5:60")
    case = sf.load_case(LCO)
    assert sf.linear(case, speed_range_m_s=(5, 60)).to_dict() == expected
    assert sf.linear(case, speed_range_m_s="5:60").to_dict() == expected


def test_overrides_are_the_command_lines_set(cli, tmp_path):
    csv = tmp_path / "history.csv"
    expected = cli.json("simulate", LCO, "--set", "structure.cantilever.torsion_frequency_rad_s=140.5",
                        "--set", "simulation.method=bdf", "--out", str(csv))
    overrides = {"structure.cantilever.torsion_frequency_rad_s": 140.5, "simulation.method": "bdf"}
    from_dict = sf.load_case(LCO, overrides)
    assert from_dict.overrides == ("structure.cantilever.torsion_frequency_rad_s=140.5",
                                   'simulation.method="bdf"')
    base = sf.load_case(LCO)
    for case in (from_dict, base.with_(**overrides), base.with_(overrides),
                 base.with_(["structure.cantilever.torsion_frequency_rad_s=140.5", "simulation.method=bdf"])):
        assert without_timing(sf.simulate(case).to_dict()) == without_timing(expected)
    assert base.overrides == () and base.path == LCO  # with_ leaves the case as it was


@pytest.mark.parametrize("overrides, text", [({"aero.stall.r100": 0.3}, "aero.stall.r100=0.3"),
                                             ({"flow.density_kg_m3": -1.0}, "flow.density_kg_m3=-1.0"),
                                             ({"simulation.method": "euler"}, 'simulation.method="euler"')])
def test_a_bad_override_raises_value_error_with_the_command_lines_message(cli, overrides, text):
    (key, value), = overrides.items()
    code, message = cli.error("linear", LCO, "--set", text)
    assert code == 2
    with pytest.raises(ValueError) as raised:
        sf.load_case(LCO, overrides)
    assert str(raised.value) == message
    with pytest.raises(ValueError) as raised:
        sf.load_case(LCO).with_({key: value})
    assert str(raised.value) == message


def test_a_missing_case_file_raises_value_error_with_the_command_lines_message(cli, tmp_path):
    missing = str(tmp_path / "missing.toml")
    with pytest.raises(ValueError) as raised:
        sf.load_case(missing)
    assert str(raised.value) == cli.error("linear", missing)[1]


@pytest.mark.parametrize("arguments, flags", [
    ({"speed_m_s": -1.0}, ["--speed", "-1"]),
    ({"speed_m_s": 12.0, "duration_s": 0.0}, ["--speed", "12", "--duration", "0"]),
    ({"speed_m_s": 12.0, "integrator": "euler"}, ["--speed", "12", "--integrator", "euler"]),
    ({"speed_m_s": 12.0, "duration_s": 100.0}, ["--speed", "12", "--duration", "100"]),
])
def test_a_bad_simulate_argument_raises_value_error_with_the_command_lines_message(cli, arguments, flags):
    # With max_step_s = 1e-6 s, 100 s needs 1e8 steps: refused before the run (check_run).
    few_steps = "simulation.max_step_s=1e-06"
    code, message = cli.error("simulate", LCO, "--set", few_steps, *flags)
    with pytest.raises(ValueError) as raised:
        sf.simulate(sf.load_case(LCO, [few_steps]), **arguments)
    # CLI11 itself refuses a name outside --integrator's list, in its own words; the module's
    # check is the library's (parse_integrator), which the command line never reaches.
    if "integrator" not in arguments:
        assert str(raised.value) == message
    else:
        assert str(raised.value).startswith("--integrator euler: unknown integrator")
    assert code == 2


def test_a_bad_speed_range_raises_value_error_with_the_command_lines_message(cli):
    message = cli.error("linear", LCO, "--speed-range", "60:5")[1]
    with pytest.raises(ValueError) as raised:
        sf.linear(sf.load_case(LCO), speed_range_m_s="60:5")
    assert str(raised.value) == message


def test_a_failed_run_raises_solver_error_with_the_command_lines_message(cli):
    code, message = cli.error("simulate", LCO, "--set", "simulation.max_steps=20")
    assert code == 3
    with pytest.raises(sf.SolverError) as raised:
        sf.simulate(sf.load_case(LCO, {"simulation.max_steps": 20}))
    assert raised.value.termination == "failed"
    assert raised.value.message == message and str(raised.value) == message


def test_every_function_and_result_field_is_documented_with_its_units(cli):
    for function in (sf.load_case, sf.simulate, sf.linear, sf.sweep, sf.Case.with_):
        assert inspect.getdoc(function)
    for name in ("speed_m_s", "duration_s", "(m/s", "(s,"):
        assert name in sf.simulate.__doc__
    assert "m/s" in sf.linear.__doc__
    # Every field the commands print is named in its result's docstring.
    fields = cli.json("simulate", LCO, "--speed", "12")
    fields.update(cli.json("simulate", STRIP, "--duration", "0.1"))
    for key in fields:
        assert key in sf.SimulationResult.__doc__, key
    for key in cli.json("linear", STRIP):
        assert key in sf.LinearResult.__doc__, key
    sweep = cli.json("sweep", LCO, "--speeds", "8:17:2", "--method", "both")
    for key in list(sweep) + list(sweep["rows"][0]):
        assert key in sf.SweepResult.__doc__, key
    assert "m/s" in sf.sweep.__doc__ and "deg" in sf.sweep.__doc__
    for column in sf.simulate(sf.load_case(LCO), 8.0, duration_s=0.01).history:
        assert column in sf.SimulationResult.__doc__, column


def test_sweep_gives_the_command_lines_json_fields_and_its_rows_as_arrays(cli):
    expected = cli.json("sweep", LCO, "--speeds", "8:17:6", "--method", "both", "--root-angles-deg", "7,8",
                        "--threads", "2")
    result = sf.sweep(sf.load_case(LCO), (8, 17, 6), method="both", root_angles_deg=[7, 8], threads=2)
    assert result.to_dict() == expected
    assert sf.sweep(sf.load_case(LCO), "8:17:6", method="both", root_angles_deg="7,8").to_dict() == expected
    rows = expected["rows"]
    assert {row["method"] for row in rows} == {"td", "hb"}  # both methods' rows are in the arrays
    np.testing.assert_array_equal(result.columns["speed_m_s"], [row["speed_m_s"] for row in rows])
    np.testing.assert_array_equal(result.columns["frequency_hz"],
                                  [np.nan if row["frequency_hz"] is None else row["frequency_hz"] for row in rows])
    assert list(result.columns["outcome"]) == [row["outcome"] for row in rows]
    assert list(result.columns["stable"]) == [row["stable"] for row in rows]


def test_sweep_runs_a_strip_theory_case_as_the_command_does(cli):
    expected = cli.json("sweep", STRIP, "--speeds", "8:14:3", "--threads", "2")
    assert sf.sweep(sf.load_case(STRIP), (8, 14, 3), threads=2).to_dict() == expected


@pytest.mark.parametrize("arguments, flags", [
    ({"speeds_m_s": "17:8:3"}, ["--speeds", "17:8:3"]),
    ({"speeds_m_s": (8, 17, 3), "descending": True}, ["--speeds", "8:17:3", "--descending"]),
    ({"speeds_m_s": (8, 17, 3), "root_angles_deg": "8,x"}, ["--speeds", "8:17:3", "--root-angles-deg", "8,x"]),
    ({"speeds_m_s": (8, 17, 3), "harmonics": 65}, ["--speeds", "8:17:3", "--harmonics", "65"]),
])
def test_a_bad_sweep_argument_raises_value_error_with_the_command_lines_message(cli, arguments, flags):
    code, message = cli.error("sweep", LCO, *flags)
    assert code == 2
    with pytest.raises(ValueError) as raised:
        sf.sweep(sf.load_case(LCO), **arguments)
    assert str(raised.value) == message
