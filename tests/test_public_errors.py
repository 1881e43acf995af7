"""A wrong value, unit or type given to a public function is the InputError the command line gives: the
same message, the field named as the option's library field, never a raw TypeError from deep inside."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from fmu_build import build_fmu
from modal_model import InputError, ModelOptions, Reduction, load_case, torsion_model
from response import (
    Chirp,
    Chug,
    Settings,
    SineDwell,
    correlate,
    frequency_range,
    frequency_response,
    nastran_deck,
    plot_bode,
    read_measured,
    run_comparison,
    run_dispersion,
    run_sweep,
    transient_response,
    update,
    write_comparison,
    write_dispersion,
)
from tests.helpers import run

CASE = load_case("atlas-fire")

#: (a script's call, the command line that gives the same value, the option)
SAME = [
    (lambda: CASE.with_temperature("-20 degX"),
     ["statespace", "atlas-fire", "--assumption", "prony", "--temperature", "-20 degX"], "--temperature"),
    (lambda: CASE.with_temperature("3 m"),
     ["statespace", "atlas-fire", "--assumption", "prony", "--temperature", "3 m"], "--temperature"),
    (lambda: CASE.with_grain_accuracy(1e-4),
     ["statespace", "atlas-fire", "--assumption", "rigid", "--grain-accuracy", "1e-4"], "--grain-accuracy"),
    (lambda: Reduction(bandwidth="500"),
     ["statespace", "atlas-fire", "--assumption", "rigid", "--reduce-bandwidth", "500"],
     "--reduce-bandwidth"),
    (lambda: frequency_range("100 Hz", "10 Hz"),
     ["bode", "atlas-fire", "--assumption", "rigid", "--frequency-range", "100 Hz", "10 Hz"],
     "--frequency-range"),
    (lambda: frequency_range("1 Hz", "10 1/s"),
     ["bode", "atlas-fire", "--assumption", "rigid", "--frequency-range", "1 Hz", "10 1/s"],
     "--frequency-range"),
    (lambda: Settings(sweep_band=("60 Hz", "5 Hz")),
     ["compare", "atlas-fire", "--sweep-band", "60 Hz", "5 Hz"], "--sweep-band"),
    (lambda: Settings(temperature_sweep=("20 degC", "-20 degC", 3)),
     ["compare", "atlas-fire", "--temperature-sweep", "20 degC", "-20 degC", "3"], "--temperature-sweep"),
    (lambda: Settings(duration="2 s", step="1 s"),
     ["compare", "atlas-fire", "--duration", "2 s", "--step", "1 s"], "--step"),
]  # fmt: skip


@pytest.mark.parametrize(("call", "argv", "flag"), SAME, ids=[s[2] + " " + s[1][-1] for s in SAME])
def test_a_script_gets_the_command_line_s_message(call, argv, flag, capsys, tmp_path):
    with pytest.raises(InputError) as raised:
        call()
    error = raised.value
    if argv[0] == "compare":
        argv = [*argv, "--out", str(tmp_path / "out")]
    code, _, err = run(capsys, *argv)
    assert code == 2 and err == f"lvtorsion: error: {flag}: {error.message}\n", (err, str(error))
    assert "\n" not in str(error) and not (tmp_path / "out").exists()


#: Anything but a number, a string or a quantity.
WRONG = st.one_of(
    st.none(),
    st.booleans(),
    st.complex_numbers(allow_nan=False),
    st.binary(max_size=4),
    st.lists(st.one_of(st.none(), st.binary(max_size=2)), max_size=3),  # never a valid (LOW, HIGH)
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.builds(object),
)

RIGID = torsion_model(CASE, "rigid", ModelOptions(reduction="none"))
SURVEY = read_measured(Path(__file__).parents[1] / "examples" / "atlas-fire-survey.csv")

#: keyword -> a call that takes that value where the command line takes a quantity
ENTRIES = {
    "Chug.frequency": lambda v: Chug(frequency=v),
    "Chug.amplitude": lambda v: Chug(amplitude=v),
    "Chug.onset": lambda v: Chug(onset=v),
    "SineDwell.frequency": lambda v: SineDwell(v),
    "Chirp.f0": lambda v: Chirp(v, 10.0, 1.0),
    "Chirp.sweep_time": lambda v: Chirp(1.0, 10.0, v),
    "Settings.duration": lambda v: Settings(duration=v),
    "Settings.step": lambda v: Settings(step=v),
    "Settings.sweep_band": lambda v: Settings(sweep_band=v),
    "Settings.sweep_band[1]": lambda v: Settings(sweep_band=(1.0, v)),
    "Settings.sweep_points": lambda v: Settings(sweep_points=v),
    "Settings.temperature_sweep": lambda v: Settings(temperature_sweep=v),
    "Settings.temperature_sweep[0]": lambda v: Settings(temperature_sweep=(v, 300.0, 3)),
    "frequency_range": lambda v: frequency_range(v, 10.0),
    "frequency_range.points": lambda v: frequency_range(1.0, 10.0, v),
    "Reduction.bandwidth": lambda v: Reduction(bandwidth=v),
    "ModelOptions.reduction": lambda v: ModelOptions(reduction=v),
    "Case.with_temperature": lambda v: CASE.with_temperature(v),
    "transient_response.duration": lambda v: transient_response(RIGID, Chug(), duration=v),
    "transient_response.signal": lambda v: transient_response(RIGID, v),
    "run_sweep.band": lambda v: run_sweep({"rigid": RIGID}, band=v),
    "frequency_response.frequency_hz": lambda v: frequency_response({"rigid": RIGID}, "attach_accel", v),
    "frequency_response.models": lambda v: frequency_response(v, "attach_accel", [1.0]),
    "run_sweep.models": lambda v: run_sweep(v),
    "transient_response.model": lambda v: transient_response(v, Chug()),
    "torsion_model.case": lambda v: torsion_model(v, "rigid"),
    "torsion_model.assumption": lambda v: torsion_model(CASE, v),
    "torsion_model.options": lambda v: torsion_model(CASE, "rigid", v),
    "run_comparison.signal": lambda v: run_comparison(CASE, v),
    "run_dispersion.vary": lambda v: run_dispersion(CASE, [v], samples=2, scheduler="synchronous"),
    "Case.with_ports": lambda v: CASE.with_ports([v]),
    "run_dispersion.scheduler": lambda v: run_dispersion(CASE, scheduler=v),
    "run_dispersion.workers": lambda v: run_dispersion(CASE, workers=v),
    "build_fmu.model": lambda v: build_fmu(v, "x.fmu"),
    "build_fmu.path": lambda v: build_fmu(RIGID, v),
    "build_fmu.experiment": lambda v: build_fmu(RIGID, "x.fmu", experiment=(v, 1e-3)),
    "plot_bode": lambda v: plot_bode(v, "x.png"),
    "write_comparison": lambda v: write_comparison(v, "out"),
    "write_dispersion": lambda v: write_dispersion(v, "out"),
    "nastran_deck.duration": lambda v: nastran_deck(CASE, "elastic", sol=112, duration=v),
    "nastran_deck.frequency_hz": lambda v: nastran_deck(CASE, "elastic", sol=111, frequency_hz=v),
    "correlate.band_hz": lambda v: correlate(CASE, "elastic", SURVEY, band_hz=v),
    "update.band_hz": lambda v: update(CASE, "elastic", SURVEY, ["damping.vehicle_ratio"], band_hz=v),
}

#: The entries where None is the default (the case's, or none at all).
DEFAULT_NONE = {
    "Settings.sweep_band", "Settings.temperature_sweep", "run_sweep.band", "Reduction.bandwidth",
    "ModelOptions.reduction", "torsion_model.options", "run_comparison.signal", "nastran_deck.frequency_hz",
    "correlate.band_hz", "update.band_hz", "run_dispersion.workers",
}  # fmt: skip


@pytest.mark.parametrize("entry", list(ENTRIES))
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(value=WRONG)
def test_a_wrong_type_is_an_input_error_naming_the_field(entry, value):
    assume(not (value is None and entry in DEFAULT_NONE))
    with pytest.raises(InputError) as raised:
        ENTRIES[entry](value)
    assert raised.value.field and "\n" not in str(raised.value)


def test_units_are_read_as_the_command_line_reads_them():
    """A string with units, a bare number string in the unit shown, a pint quantity and a number agree;
    a frequency converts by kind (rad/s -> Hz by 2π), a temperature by its offset."""
    from modal_model.units import registry

    q = registry().Quantity
    assert Chug(frequency="251.32741228718345 rad/s").frequency == pytest.approx(40.0, rel=1e-15)
    assert Chug(frequency=q(40, "Hz")) == Chug(frequency="40") == Chug(frequency=40)
    assert Chug(amplitude="12 kN*m").amplitude == 12e3 and Chug(onset="100 ms").onset == pytest.approx(0.1)
    assert Settings(step="0.5 ms", duration=q(1.2, "s")).step == pytest.approx(5e-4)
    assert Reduction(bandwidth="500 Hz").bandwidth == pytest.approx(2 * 3.141592653589793 * 500)
    assert Reduction(states=40).tolerance is None  # the states replace the default tolerance
    assert CASE.with_temperature(q(-20, "degC")).temperature == pytest.approx(253.15)
    assert CASE.with_temperature("-4 degF").temperature == pytest.approx(253.15)
    assert Settings(temperature_sweep=("-40 degC", 333.15, 3)).temperature_sweep == pytest.approx(
        (233.15, 333.15, 3)
    )
    assert frequency_range("1 Hz", "2 Hz", 3) == pytest.approx([1.0, 2**0.5, 2.0])
    one = frequency_response(RIGID, "attach_accel", [1.0, 2.0])  # one model: keyed by its law
    assert list(one.response) == ["rigid"]


def test_workers_for_a_scheduler_of_its_own_and_a_scheduler_nobody_runs_are_refused_before_any_work():
    with pytest.raises(InputError, match="the scheduler given has its own workers"):
        run_dispersion(CASE, scheduler="tcp://127.0.0.1:1", workers=2)
    with pytest.raises(
        InputError, match=r"--scheduler: cannot reach the Dask scheduler at tcp://127\.0\.0\.1:1"
    ):
        run_dispersion(CASE, scheduler="tcp://127.0.0.1:1")


def test_tunable_ranges_and_study_overrides_take_units():
    from modal_model.case.chug import chug_values
    from modal_model.tunable import read_range

    assert read_range("temperature", ("-40 degC", 333.15)) == pytest.approx((233.15, 333.15))
    assert read_range("vehicle_damping_ratio", ("0.5 %", 0.02)) == pytest.approx((0.005, 0.02))
    assert chug_values({"frequency": "251.32741228718345 rad/s", "step": "0.5 ms"}, "overrides") == (
        pytest.approx({"frequency": 40.0, "step": 5e-4})
    )
    for call, field in (
        (lambda: read_range("temperatures", (1, 2)), "--tunable"),
        (lambda: read_range("temperature", "-40 degC..60 degC"), "--tunable"),
        (lambda: chug_values({"frequency": "40 m"}, "overrides"), "overrides.frequency"),
        (lambda: chug_values({"freq": 40}, "overrides"), "overrides"),
    ):
        with pytest.raises(InputError) as raised:
            call()
        assert raised.value.field == field


def _public_functions():
    import inspect

    import fmu_build
    import modal_model
    import response

    for package in (modal_model, fmu_build, response):
        for name in package.__all__:
            function = getattr(package, name)
            if inspect.isfunction(function):
                needed = [
                    p
                    for p in inspect.signature(function).parameters.values()
                    if p.default is p.empty and p.kind is p.POSITIONAL_OR_KEYWORD
                ]
                if needed:
                    yield pytest.param(function, len(needed), id=f"{package.__name__}.{name}")


@pytest.mark.parametrize(("function", "arguments"), list(_public_functions()))
def test_every_public_function_refuses_a_wrong_object_by_name(function, arguments):
    """Each public function given an object of no kind it takes (its first argument; the others None):
    InputError in one line, whatever the function (a case, a model, a result, a path, numbers)."""
    with pytest.raises(InputError) as raised:
        function(object(), *[None] * (arguments - 1))
    assert raised.value.field and "\n" not in str(raised.value)
