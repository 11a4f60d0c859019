"""Every analysis of the module once on a shipped case against the command line's JSON for the
same input (equal to the printed digits: the same builder), and against an independent answer
where one exists (the full monodromy against Krylov, a loop file read back)."""

import math

import numpy as np
import pytest

import stallflutter as sf
from conftest import SOURCE_DIR, case_path

LCO = case_path("stall-flutter-lco.toml")
STRIP = case_path("stall-flutter-strip.toml")
MCALISTER = str(SOURCE_DIR / "data" / "mcalister-frame-10022-cl.csv")
# The McAlister fit of docs/identification.md: its polar, its motion.
MCALISTER_SET = {"aero.lift.a0_per_rad": 2 * math.pi, "aero.polar.stall_angle_deg": 14,
                 "aero.polar.lift_deviation_slope_per_rad": 10}
MCALISTER_FLAGS = ["--set", f"aero.lift.a0_per_rad={2 * math.pi!r}", "--set", "aero.polar.stall_angle_deg=14",
                   "--set", "aero.polar.lift_deviation_slope_per_rad=10"]


def read_csv(path):
    """A CSV with '#' comment lines as {column: float64 array}, parsed here (not by the module)."""
    lines = [line for line in open(path, encoding="utf-8").read().splitlines() if line and not line.startswith("#")]
    names = lines[0].split(",")
    table = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    return {name: table[:, k] for k, name in enumerate(names)}


def without_timing(value):
    """The JSON without the fields that measure the run (wall_time_s, timing), at any depth."""
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in ("wall_time_s", "timing")}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


def test_static_gives_the_command_lines_json_fields(cli):
    expected = cli.json("static", LCO, "--speeds", "5:25:5")
    result = sf.static(sf.load_case(LCO), (5, 25, 5))
    assert result.to_dict() == expected
    points = sf.columns(result.points)
    np.testing.assert_array_equal(points["speed_m_s"], [p["speed_m_s"] for p in expected["points"]])


def test_hb_gives_the_command_lines_json_fields_at_an_amplitude_and_over_amplitudes(cli):
    case = sf.load_case(LCO)
    assert sf.hb(case, amplitude=0.05).to_dict() == cli.json("hb", LCO, "--amplitude", "0.05")
    sweep = sf.hb(case, amplitudes=(0.02, 0.08, 4))
    assert [r.to_dict() for r in sweep] == cli.json("hb", LCO, "--amplitudes", "0.02:0.08:4")
    listing = cli.json("hb", case_path("seed-listing.toml"), "--amplitude", "0.05", "--listing-constants")
    assert sf.hb(sf.load_case(case_path("seed-listing.toml")), amplitude=0.05,
                 listing_constants=True).to_dict() == listing


def test_hb_refuses_a_strip_case_with_the_command_lines_message(cli):
    code, message = cli.error("hb", STRIP, "--amplitude", "0.05")
    assert code == 2
    with pytest.raises(ValueError) as raised:
        sf.hb(sf.load_case(STRIP), amplitude=0.05)
    assert str(raised.value) == message


def test_hbn_of_a_strip_case_is_the_hb_commands_hbn(cli):
    expected = cli.json("hb", STRIP, "--method", "hbn", "--speed", "12", "--harmonics", "4")
    assert sf.hbn(sf.load_case(STRIP), 12.0, harmonics=4).to_dict() == expected


def test_hbn_of_a_two_mode_case_is_crosschecks_hbn_and_matches_the_time_domain(cli):
    expected = cli.json("crosscheck", LCO, "--speed", "14", "--harmonics", "8")
    result = sf.hbn(sf.load_case(LCO), 14.0, harmonics=8)
    assert result.to_dict() == without_timing(expected)["hb"]
    # HB-8 against the settled cycle: crosscheck documents agreement to about 1e-5 in frequency.
    assert result.frequency_hz == pytest.approx(expected["td"]["frequency_hz"], rel=1e-5)


def test_crosscheck_gives_the_command_lines_json_fields(cli):
    expected = cli.json("crosscheck", LCO, "--speed", "14", "--harmonics", "6")
    result = sf.crosscheck(sf.load_case(LCO), 14.0, harmonics=6)
    assert without_timing(result.to_dict()) == without_timing(expected)


def test_floquet_matches_simulate_and_the_full_monodromy_matches_krylov(cli):
    expected = cli.json("simulate", LCO, "--speed", "14")
    case = sf.load_case(LCO)
    krylov = sf.floquet(case, 14.0)
    assert krylov.ok and krylov.method == "krylov"
    assert krylov.largest_nontrivial_modulus == expected["stability"]["largest_multiplier_modulus"]
    assert krylov.stable == expected["stability"]["stable"]
    full = sf.floquet(case, 14.0, method="full_monodromy")
    assert full.monodromy.shape[0] == full.monodromy.shape[1] == full.multipliers.size
    np.testing.assert_allclose(np.sort(np.abs(np.linalg.eigvals(full.monodromy)))[::-1], np.abs(full.multipliers),
                               rtol=1e-12, atol=1e-14)
    # Issue 16's criterion: Krylov's dominant multiplier agrees with the full monodromy to 1e-8.
    assert krylov.largest_nontrivial_modulus == pytest.approx(full.largest_nontrivial_modulus, abs=1e-8)
    assert abs(full.trivial_multiplier - 1) < 1e-6


def test_floquet_of_a_run_without_a_cycle_raises_solver_error():
    with pytest.raises(sf.SolverError) as raised:
        sf.floquet(sf.load_case(LCO), 5.0)
    assert raised.value.termination == "decayed" and "no limit cycle" in raised.value.message


def test_continue_branch_gives_the_hb_rows_of_the_sweep_command(cli):
    expected = cli.json("sweep", LCO, "--speeds", "10:17:2", "--method", "hb")
    branch = sf.continue_branch(sf.load_case(LCO), (10, 17))
    assert branch.to_dict() == expected
    rows = [row for row in expected["rows"] if row["method"] == "hb"]
    assert rows and branch.points["speed_m_s"].size == len(rows)
    np.testing.assert_array_equal(branch.points["alpha_amplitude_deg"], [r["alpha_amplitude_deg"] for r in rows])


def test_loop_gives_the_loop_file_of_the_command_line(cli, tmp_path):
    flags = ["--mean-deg", "10", "--amplitude-deg", "6", "--reduced-frequency", "0.1", "--samples", "64"]
    done = cli.run("loop", LCO, *flags, "--out", str(tmp_path / "cli.csv"))
    assert done.returncode == 0, done.stderr
    table = read_csv(tmp_path / "cli.csv")
    kept = tmp_path / "python.csv"
    loop = sf.loop(sf.load_case(LCO), 10, 6, 0.1, samples=64, out=str(kept))
    assert list(loop) == list(table)
    for name in loop:
        np.testing.assert_array_equal(loop[name], table[name], err_msg=name)  # the same text read back
    assert kept.read_text() == (tmp_path / "cli.csv").read_text().replace(str(tmp_path / "cli.csv"), str(kept))


def test_fourier_of_a_loop_file_and_of_its_arrays_is_the_command_lines(cli, tmp_path):
    expected = cli.json("fourier", MCALISTER, "--mean-deg", "12", "--amplitude-deg", "9.9")
    assert sf.fourier(MCALISTER, mean_deg=12, amplitude_deg=9.9).to_dict() == expected
    loop = sf.loop(sf.load_case(LCO), 10, 6, 0.1, samples=64)
    path = tmp_path / "loop.csv"
    cli.run("loop", LCO, "--mean-deg", "10", "--amplitude-deg", "6", "--reduced-frequency", "0.1", "--samples", "64",
            "--out", str(path))
    from_file = cli.json("fourier", str(path))
    from_arrays = sf.fourier(loop).to_dict()
    # The arrays are written with all their digits, the command's file with 12: the same loop to
    # rounding, and the loop file's name differs.
    assert from_arrays.keys() == from_file.keys() and from_arrays["rows"] == from_file["rows"] == 64
    assert from_arrays["harmonics"].keys() == from_file["harmonics"].keys() >= {"alpha_deg", "cl", "cm"}
    for key, harmonics in from_file["harmonics"].items():
        for name, value in harmonics.items():
            # 12 digits in the file: each coefficient to about 1e-11 of the loads' scale (1).
            assert from_arrays["harmonics"][key][name] == pytest.approx(value, rel=1e-9, abs=1e-11), (key, name)


def test_fit_gives_the_command_lines_json_fields_for_the_documented_mcalister_fit(cli, tmp_path):
    expected = cli.json("fit", LCO, MCALISTER, "--motion", f"{MCALISTER}:12:9.9:0.098", "--admissible",
                        *MCALISTER_FLAGS, "--out", str(tmp_path / "cli.toml"))
    case = sf.load_case(LCO, MCALISTER_SET)
    result = sf.fit(case, MCALISTER, motions=[(0, 12, 9.9, 0.098)], admissible=True, out=str(tmp_path / "py.toml"))
    fields = result.to_dict()
    assert without_timing(fields) == without_timing(expected)
    assert result.termination == "converged"
    # The fitted case file is the command's.
    assert sf.load_case(str(tmp_path / "py.toml")).to_dict() == sf.load_case(str(tmp_path / "cli.toml")).to_dict()


def test_fit_takes_loops_as_arrays(cli):
    data = read_csv(MCALISTER)
    loop = {"alpha_deg": data["alpha_deg"], "cl": data["cl"]}
    from_arrays = sf.fit(sf.load_case(LCO, MCALISTER_SET), loop, motions=[(0, 12, 9.9, 0.098)], admissible=True)
    from_file = sf.fit(sf.load_case(LCO, MCALISTER_SET), MCALISTER, motions=[(0, 12, 9.9, 0.098)], admissible=True)
    for name, c in from_file.coefficients.items():
        assert from_arrays.coefficients[name]["value"] == pytest.approx(c["value"], rel=1e-9), name


def test_modes_gives_the_command_lines_json_fields(cli, tmp_path):
    case = case_path("goland-wing.toml")
    expected = cli.json("modes", case, "--stations", "11")
    assert sf.modes(sf.load_case(case), stations=11).to_dict() == expected


def test_study_gives_the_command_lines_summary_and_samples_file(cli, tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(f'case = "{LCO}"\n[sampling]\nmethod = "latin_hypercube"\nsamples = 6\n'
                     '[analyses]\nlco_speeds_m_s = [14.0]\n'
                     '[[inputs]]\nkey = "aero.stall.r10"\ndistribution = "uniform"\nlower = 0.2\nupper = 0.3\n')
    expected = cli.json("study", str(study), "--out", str(tmp_path / "cli.csv"), "--threads", "2")
    result = sf.study(str(study), out=str(tmp_path / "py.csv"), threads=2)
    assert result.to_dict() == expected
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()


def test_a_case_from_its_dict_is_the_same_case(cli):
    case = sf.load_case(LCO, {"aero.stall.r10": 0.3})
    table = case.to_dict()
    assert table["aero"]["stall"]["r10"] == 0.3
    again = sf.Case.from_dict(table)
    assert again.path == "<dict>" and again.text is not None
    expected = cli.json("simulate", LCO, "--set", "aero.stall.r10=0.3", "--speed", "14")
    run = sf.simulate(again, 14.0, history=False)
    assert {k: v for k, v in run.to_dict().items() if k not in ("wall_time_s", "steps", "rhs_evaluations")} == \
        {k: v for k, v in sf.simulate(case, 14.0, history=False).to_dict().items()
         if k not in ("wall_time_s", "steps", "rhs_evaluations")}
    assert run.frequency_hz == pytest.approx(expected["frequency_hz"], rel=1e-9)
    # Overrides and with_ on a case from a dict, and the commands run on it.
    assert again.with_({"aero.stall.r10": 0.25}).to_dict()["aero"]["stall"]["r10"] == 0.25
    assert sf.static(again, (5, 10, 2)).to_dict() == cli.json("static", LCO, "--set", "aero.stall.r10=0.3",
                                                             "--speeds", "5:10:2")


def test_a_bad_dict_raises_value_error_naming_the_key_and_value(cli):
    table = sf.load_case(LCO).to_dict()
    table["aero"]["stall"]["r10"] = "high"
    with pytest.raises(ValueError) as raised:
        sf.Case.from_dict(table)
    assert "<dict>" in str(raised.value) and "aero.stall.r10" in str(raised.value)
    table = sf.load_case(LCO).to_dict()
    table["flow"]["speed_knots"] = 20
    with pytest.raises(ValueError) as raised:
        sf.Case.from_dict(table)
    assert "flow.speed_knots" in str(raised.value)
    with pytest.raises(TypeError):
        sf.Case.from_dict({"model": {"name": object()}})


def test_fit_out_on_a_case_from_a_dict_is_refused_saying_why(tmp_path):
    case = sf.Case.from_dict(sf.load_case(LCO, MCALISTER_SET).to_dict())
    with pytest.raises(ValueError) as raised:
        sf.fit(case, MCALISTER, motions=[(0, 12, 9.9, 0.098)], out=str(tmp_path / "f.toml"))
    assert "from_dict" in str(raised.value)
    assert not (tmp_path / "f.toml").exists()


@pytest.mark.parametrize("call, flags", [
    (lambda c: sf.static(c, (5, 1, 3)), ["static", LCO, "--speeds", "5:1:3"]),
    (lambda c: sf.crosscheck(c, 14.0, harmonics=0), ["crosscheck", LCO, "--speed", "14", "--harmonics", "0"]),
    (lambda c: sf.modes(c, stations=1), ["modes", LCO, "--stations", "1"]),
    (lambda c: sf.loop(c, 10, 5, 0.1, samples=4), ["loop", LCO, "--mean-deg", "10", "--amplitude-deg", "5",
                                                   "--reduced-frequency", "0.1", "--samples", "4", "--out", "x.csv"]),
])
def test_a_bad_argument_raises_value_error_with_the_command_lines_message(cli, call, flags):
    code, message = cli.error(*flags)
    assert code == 2
    with pytest.raises(ValueError) as raised:
        call(sf.load_case(LCO))
    assert str(raised.value) == message


def test_every_new_function_is_documented_with_its_units():
    for function in (sf.static, sf.hb, sf.hbn, sf.crosscheck, sf.floquet, sf.continue_branch, sf.loop, sf.fourier,
                     sf.fit, sf.modes, sf.study, sf.Case.from_dict, sf.Case.to_dict):
        assert function.__doc__ and ("Returns" in function.__doc__ or "Args" in function.__doc__
                                     or function is sf.Case.to_dict), function
    for text in ("m/s", "deg"):
        assert text in sf.static.__doc__ + sf.hbn.__doc__ + sf.loop.__doc__


def test_a_strip_runs_history_has_every_column_of_the_command_lines_csv(cli, tmp_path):
    csv = tmp_path / "strip.csv"
    done = cli.run("simulate", STRIP, "--duration", "0.3", "--out", str(csv))
    assert done.returncode == 0, done.stderr
    table = read_csv(csv)
    run = sf.simulate(sf.load_case(STRIP), duration_s=0.3)
    assert list(run.history) == list(table) and "alpha_tip_deg" in table
    for name, column in table.items():
        # 12 significant digits in the file: a relative rounding of at most 5e-12.
        np.testing.assert_allclose(run.history[name], column, rtol=1e-11, atol=1e-300, err_msg=name)


def test_the_type_stubs_declare_every_public_name_with_the_same_parameters():
    import ast
    import inspect
    from pathlib import Path

    stubs = ast.parse((Path(sf.__file__).parent / "__init__.pyi").read_text())
    declared = {node.name: node for node in stubs.body if isinstance(node, (ast.FunctionDef, ast.ClassDef))}
    for name in sf.__all__:
        assert name in declared, name
        if isinstance(declared[name], ast.FunctionDef):
            arguments = declared[name].args
            stub = [a.arg for a in arguments.posonlyargs + arguments.args + arguments.kwonlyargs]
            assert stub == list(inspect.signature(getattr(sf, name)).parameters), name
