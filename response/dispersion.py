"""Dispersion (Monte Carlo) studies of the chug response, run on Dask.

A study varies case-file fields (``--vary "propellant.shear_modulus=uniform(150 psi, 250 psi)"``), and for
each sample builds the case from a copy of its TOML document with the sampled values written in (so a
sampled value passes the same checks as one in a case file), builds every assumption's state-space model,
runs the chug transient with the exact modal ZOH stepper and records the peak |y| of every output.

Reproducibility: sample k draws its values from its own generator, ``SeedSequence(seed).spawn(N)[k]``, in
the order the variations are given, so a sample's inputs and results do not depend on the engine, the batch
size or the number of workers. Engines: ``synchronous`` (in this process, the reference), ``local`` (an
embedded ``dask.distributed.LocalCluster``, one single-threaded worker process per core) or the address of
an existing Dask scheduler. One task per batch of samples; a lost worker's batch is retried by Dask.
"""

from __future__ import annotations

import collections
import copy
import dataclasses
import json
import math
import os
import re
import time as clock
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pint

from modal_model import Case, InputError
from modal_model.case import case_from_document
from modal_model.case.chug import CHUG_UNITS
from modal_model.models import ModelOptions, statespace
from modal_model.outputs import names_of
from modal_model.outputs import output_units as units_of
from modal_model.units import number_and_unit, registry
from modal_model.zoh import ZohStepper

from .compare import CAUSAL_OUTPUTS, Settings
from .signals import Chug
from .threads import one_thread

DISTRIBUTIONS = {
    "normal": "normal(MEAN, SD)",
    "uniform": "uniform(LOW, HIGH)",
    "lognormal": "lognormal(MEDIAN, FACTOR)",
}
#: Not a case-file field: one factor on every spring of [vehicle].
STIFFNESS_SCALE = "vehicle.stiffness_scale"
#: Percentiles of the summary: the 99.87th is the one-sided 3-sigma load.
PERCENTILES = {"p50": 50.0, "p95": 95.0, "p99": 99.0, "p99_87": 99.87}


@dataclass(frozen=True)
class Variation:
    """One varied field: ``field = distribution(a, b)``, with `a`, `b` in `unit`.

    `unit` is the unit the sampled values are written in (and reported in); "" for a plain number. A
    temperature in an offset unit (degC, degF) takes normal or uniform only.
    """

    field: str
    distribution: str
    a: float
    b: float
    unit: str

    @property
    def short_unit(self) -> str:
        return f"{registry().Unit(self.unit):~}".replace(" ", "") if self.unit else "-"

    @property
    def label(self) -> str:
        """The samples.csv column: field and unit."""
        return f"{self.field} [{self.short_unit}]"

    def describe(self) -> str:
        unit = f" {self.short_unit}" if self.unit else ""
        second = unit
        if self.distribution == "lognormal":
            second = ""  # the factor is a plain number
        elif self.distribution == "normal" and self.unit and _offset(registry().Unit(self.unit)):
            second = " K" if self.unit == "degree_Celsius" else " delta_degF"  # a spread, not a temperature
        return f"{self.field} = {self.distribution}({self.a:g}{unit}, {self.b:g}{second})"

    def sample(self, rng: np.random.Generator) -> float:
        if self.distribution == "normal":
            return self.a + self.b * rng.standard_normal()
        if self.distribution == "uniform":
            return self.a + (self.b - self.a) * rng.random()
        return self.a * math.exp(math.log(self.b) * rng.standard_normal())  # lognormal: median, factor

    def write(self, document: dict, value: float) -> None:
        """Put `value` into the (copied) case document, with its unit, as a case file would have it."""
        if self.field == STIFFNESS_SCALE:
            return
        *parents, leaf = self.field.split(".")
        table = document
        for key in parents:
            table = table.setdefault(key, {})  # [chug] may be absent: the built-in values apply
        table[leaf] = f"{value!r} {self.unit}" if self.unit else value


def _chug_defaults() -> dict[str, object]:
    """What a case without [chug] runs: the built-in chug and run settings, as a case file writes them."""
    defaults = {f.name: getattr(Chug(), f.name) for f in dataclasses.fields(Chug)}
    defaults |= {"duration": Settings().duration, "step": Settings().step}
    return {k: f"{v!r} {CHUG_UNITS[k]}" if CHUG_UNITS[k] else v for k, v in defaults.items()}


def _field_value(document: dict, name: str) -> object:
    """The current value of a dotted field of the document, or InputError naming the fields one can vary."""
    if name == STIFFNESS_SCALE:
        if "vehicle" not in document:
            raise InputError("--vary", f"{name}: the case has no [vehicle]")
        return 1.0
    section, _, key = name.partition(".")
    if section == "chug" and key in CHUG_UNITS:  # the built-in value where the case has none
        return document.get("chug", {}).get(key, _chug_defaults()[key])
    table: object = document
    for key in name.split("."):
        if not isinstance(table, dict) or key not in table:
            raise InputError(
                "--vary",
                f"unknown field {name!r}; fields with a value: {', '.join(variable_fields(document))}",
            )
        table = table[key]
    if not _is_value(table):
        raise InputError("--vary", f"{name} is not a single number or quantity (it is {table!r})")
    return table


def _is_value(value: object) -> bool:
    """A plain number, or a string that is a number with units ("200 psi"); not a name such as "24"."""
    if isinstance(value, bool):
        return False
    if isinstance(value, int | float):
        return True
    return (
        isinstance(value, str)
        and re.match(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*[^\d\s]", value) is not None
    )


def variable_fields(document: dict) -> list[str]:
    """Every dotted field of the document that holds one number or quantity, and the stiffness scale."""
    found = []

    def walk(table: dict, prefix: str) -> None:
        for key, value in table.items():
            if isinstance(value, dict):
                walk(value, f"{prefix}{key}.")
            elif _is_value(value):
                found.append(f"{prefix}{key}")

    walk({k: v for k, v in document.items() if k != "dispersion"}, "")
    found += [f"chug.{k}" for k in CHUG_UNITS if f"chug.{k}" not in found]
    return [*found, *([STIFFNESS_SCALE] if "vehicle" in document else [])]


def _quantity(text: str, where: str) -> pint.Quantity:
    try:
        value = number_and_unit(str(text))
    except (pint.PintError, ValueError, TypeError, AttributeError, SyntaxError) as exc:
        raise InputError(where, f"cannot read {str(text).strip()!r} as a quantity ({exc})") from None
    if not math.isfinite(float(value.magnitude)):
        raise InputError(where, f"{str(text).strip()!r} is not finite")
    return value


def _offset(unit: pint.Unit) -> bool:
    return str(unit) in ("degree_Celsius", "degree_Fahrenheit")


def _difference_unit(unit: pint.Unit) -> pint.Unit:
    """The unit of a difference of `unit` (5 K of spread is 5 delta_degC around a mean in degC)."""
    ureg = registry()
    return {"degree_Celsius": ureg.delta_degC, "degree_Fahrenheit": ureg.delta_degF}.get(str(unit), unit)


def parse_variation(text: str, document: dict) -> Variation:
    """``NAME=DIST(A, B)`` -> :class:`Variation`, checked against the case document.

    The values take the units the user writes (converted into the first value's unit), which must have the
    dimension of the field's value in the case file; a plain-number field takes plain numbers.
    """
    match = re.fullmatch(r"\s*([\w.]+)\s*=\s*(\w+)\s*\((.*)\)\s*", text)
    if not match:
        raise InputError(
            "--vary", f"expected NAME=DIST(A, B), e.g. 'chug.frequency=normal(40 Hz, 2 Hz)'; got {text!r}"
        )
    name, kind, arguments = match.groups()
    where = f"--vary {name}"
    if kind not in DISTRIBUTIONS:
        raise InputError(
            where, f"unknown distribution {kind!r}; allowed: {', '.join(DISTRIBUTIONS.values())}"
        )
    parts = [p.strip() for p in arguments.split(",")]
    if len(parts) != 2 or not all(parts):
        raise InputError(where, f"{kind} takes two values: {DISTRIBUTIONS[kind]}")
    current = _field_value(document, name)
    reference = _quantity(current, where) if isinstance(current, str) else registry().Quantity(float(current))
    first, second = (_quantity(p, where) for p in parts)
    if first.dimensionality != reference.dimensionality:
        raise InputError(
            where,
            f"{parts[0]!r} has dimension {first.dimensionality}, but {name} is {reference.dimensionality} "
            f"(the case file has {current!r})",
        )
    unit = first.units
    a = float(first.magnitude)
    if kind == "lognormal":
        if _offset(unit):
            raise InputError(where, "lognormal needs an absolute scale: give the temperature in K")
        if not second.dimensionless:
            raise InputError(where, f"the FACTOR of lognormal is a plain number >= 1; got {parts[1]!r}")
        b = float(second.magnitude)
        if not (a > 0 and b >= 1):
            raise InputError(
                where, f"lognormal needs MEDIAN > 0 and FACTOR >= 1; got {parts[0]!r}, {parts[1]!r}"
            )
    elif kind == "normal":
        if second.dimensionality != reference.dimensionality:
            raise InputError(
                where,
                f"SD {parts[1]!r} has dimension {second.dimensionality}, not {reference.dimensionality}",
            )
        spread = registry().Quantity(float(second.magnitude), _difference_unit(second.units))
        b = float(spread.to(_difference_unit(unit)).magnitude)
        if b < 0:
            raise InputError(where, f"SD must be >= 0; got {parts[1]!r}")
    else:
        if second.dimensionality != reference.dimensionality:
            raise InputError(
                where, f"{parts[1]!r} has dimension {second.dimensionality}, not {reference.dimensionality}"
            )
        b = float(second.to(unit).magnitude)
        if b < a:
            raise InputError(where, f"uniform needs LOW <= HIGH; got {parts[0]!r}, {parts[1]!r}")
    return Variation(name, kind, a, b, "" if first.dimensionless else str(unit))


@dataclass(frozen=True, eq=False, kw_only=True)
class Study:
    """What a study runs: picklable, sent once to every worker.

    Attributes
    ----------
    case_name, source : str
        The case (name, and where it came from: relative paths inside it are resolved from there).
    document : dict
        The case's TOML document; each sample changes a copy.
    variations : tuple of Variation
    assumptions : tuple of str
    options : ModelOptions
        How each sample's models are built.
    samples, seed : int
    overrides : dict
        Chug and run values from the command line (SI), applied to every sample after its document.
    """

    case_name: str
    source: str
    document: dict
    variations: tuple[Variation, ...]
    assumptions: tuple[str, ...]
    options: ModelOptions
    samples: int
    seed: int
    overrides: dict = field(default_factory=dict)

    def seeds(self) -> list[np.random.SeedSequence]:
        return np.random.SeedSequence(self.seed).spawn(self.samples)


@dataclass(frozen=True)
class Sample:
    """One sample's inputs (in the variations' units) and peaks: assumption -> output -> peak |y| (SI)."""

    index: int
    inputs: tuple[float, ...]
    peaks: dict[str, dict[str, float]]
    error: str | None
    seconds: float


def _scaled_vehicle(case: Case, factor: float) -> Case:
    """Every spring of the vehicle times `factor` (the vehicle and the coupled system both)."""
    if factor <= 0:
        raise InputError(STIFFNESS_SCALE, f"must be > 0; got {factor!r}")
    section = case.sections["vehicle"]
    springs = tuple(dataclasses.replace(s, stiffness=s.stiffness * factor) for s in section.springs)
    shaft = section.shaft
    if shaft is not None:
        shaft = dataclasses.replace(shaft, shear_modulus=shaft.shear_modulus * factor)
    return case.with_section("vehicle", dataclasses.replace(section, springs=springs, shaft=shaft))


@dataclass(frozen=True, eq=False)
class _Runner:
    """One assumption's model, ready to run: output names, the exact stepper, the slices of each quantity."""

    outputs: tuple[str, ...]
    stepper: ZohStepper
    slices: dict[str, list[str]]


#: The models of the last few distinct systems, per worker process. A sample that changes only [chug]
#: (frequency, amplitude, ...) reuses its system's models: building them (the prony model's eigen-
#: decomposition above all) is most of a sample's cost.
_RUNNERS: collections.OrderedDict[str, dict[str, _Runner]] = collections.OrderedDict()
_RUNNER_CACHE_SIZE = 4


def _runners(study: Study, document: dict, factor: float) -> dict[str, _Runner]:
    key = json.dumps(
        [{k: v for k, v in document.items() if k != "chug"}, factor, study.assumptions, repr(study.options),
         study.case_name, study.source],
        sort_keys=True,
        default=str,
    )  # fmt: skip
    if key in _RUNNERS:
        _RUNNERS.move_to_end(key)
        return _RUNNERS[key]
    case = case_from_document(study.case_name, study.source, document)
    if factor != 1.0:
        case = _scaled_vehicle(case, factor)
    runners = {}
    for assumption in study.assumptions:
        model = statespace(case, assumption, study.options)
        slices = {}
        for key in CAUSAL_OUTPUTS:
            names = names_of(model.outputs, key)
            if None not in names:
                slices[key] = list(names.values())
        runners[assumption] = _Runner(tuple(model.output_units), model.stepper(), slices)
    _RUNNERS[key] = runners
    while len(_RUNNERS) > _RUNNER_CACHE_SIZE:
        _RUNNERS.popitem(last=False)
    return runners


def sample_peaks(runners: dict[str, _Runner], chug: Chug, duration: float, step: float) -> dict:
    """Peak |y| of every output of every assumption, and for each per-slice quantity the worst slice's."""
    t = np.arange(0.0, duration + 0.5 * step, step)
    torque = chug.torque(t)
    peaks = {}
    for assumption, runner in runners.items():
        y = runner.stepper.simulate(torque, step)  # from rest, local state: the stepper is reusable
        values = {name: float(v) for name, v in zip(runner.outputs, np.abs(y).max(axis=0), strict=True)}
        for prefix, names in runner.slices.items():
            values[prefix] = max(values[n] for n in names)
        peaks[assumption] = values
    return peaks


def run_sample(study: Study, index: int, seed: np.random.SeedSequence) -> Sample:
    """Draw sample `index`, build its case and run it; a failure is recorded, not raised."""
    start = clock.perf_counter()
    rng = np.random.default_rng(seed)
    inputs = tuple(v.sample(rng) for v in study.variations)
    try:
        document = copy.deepcopy(study.document)
        factor = 1.0
        for variation, value in zip(study.variations, inputs, strict=True):
            variation.write(document, value)
            if variation.field == STIFFNESS_SCALE:
                factor = value
        runners = _runners(study, document, factor)
        values = case_from_document(study.case_name, study.source, document).chug | study.overrides
        duration, step = values.pop("duration", Settings().duration), values.pop("step", Settings().step)
        peaks = sample_peaks(runners, Chug(**values), duration, step)
        error = None
    except (InputError, np.linalg.LinAlgError, ValueError, ArithmeticError) as exc:
        peaks, error = {}, str(exc)
    return Sample(index, inputs, peaks, error, clock.perf_counter() - start)


def run_batch(study: Study, indices: Sequence[int]) -> list[Sample]:
    """One task: the samples `indices` (seeds from the study, so any batch gives the same samples), with one
    native thread whichever process runs it (:mod:`response.threads`)."""
    seeds = study.seeds()
    with one_thread():
        return [run_sample(study, k, seeds[k]) for k in indices]


def batches(samples: int, workers: int) -> list[list[int]]:
    """About four batches per worker (load balance against task overhead), at most 50 samples each."""
    size = max(1, min(50, math.ceil(samples / (4 * max(workers, 1)))))
    return [list(range(k, min(k + size, samples))) for k in range(0, samples, size)]


@dataclass(frozen=True, eq=False)
class DispersionResult:
    """A finished study (result object): its samples in index order and how it ran."""

    study: Study
    samples: list[Sample]
    engine: str
    workers: int
    seconds: float

    @property
    def failed(self) -> list[Sample]:
        return [s for s in self.samples if s.error is not None]

    def outputs(self, assumption: str) -> list[str]:
        good = next((s for s in self.samples if s.error is None), None)
        return [] if good is None else list(good.peaks[assumption])

    def values(self, assumption: str, output: str) -> np.ndarray:
        """Peaks of `output` over the samples that ran (index order)."""
        return np.array([s.peaks[assumption][output] for s in self.samples if s.error is None])

    def inputs(self) -> np.ndarray:
        """(samples that ran, variations) inputs."""
        rows = [s.inputs for s in self.samples if s.error is None]
        return np.array(rows, dtype=float).reshape(len(rows), len(self.study.variations))


def run_study(
    study: Study,
    scheduler: str = "local",
    workers: int | None = None,
    on_done: Callable[[int], None] | None = None,
) -> DispersionResult:
    """Run every sample of `study` on the engine asked for.

    Parameters
    ----------
    scheduler : str
        "synchronous" (in this process), "local" (an embedded LocalCluster) or a Dask scheduler address
        (``tcp://HOST:PORT``).
    workers : int, optional
        Worker processes of the local cluster (default: one per core); for a remote scheduler, what it
        has.
    on_done : callable, optional
        Called with the number of samples of each finished batch (progress).
    """
    if scheduler not in ("synchronous", "local") and not re.match(r"^(tcp|tls|inproc|ucx)://", scheduler):
        raise InputError("--scheduler", f"expected synchronous, local or tcp://HOST:PORT; got {scheduler!r}")
    start = clock.perf_counter()
    if scheduler == "synchronous":
        samples = []
        for batch in batches(study.samples, 1):
            samples += run_batch(study, batch)
            if on_done:
                on_done(len(batch))
        return DispersionResult(study, samples, "synchronous", 1, clock.perf_counter() - start)
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler == "local":
        count = workers or os.cpu_count() or 1
        cluster = LocalCluster(
            n_workers=count, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=40
        )
        client = Client(cluster)
        engine = f"dask LocalCluster ({count} worker processes)"
    else:
        try:
            client = Client(scheduler, timeout="5s")
        except (OSError, TimeoutError) as exc:
            raise InputError(
                "--scheduler", f"cannot reach the Dask scheduler at {scheduler}: {exc}"
            ) from None
        count = len(client.scheduler_info()["workers"])
        engine = f"dask scheduler {scheduler} ({count} workers)"
    try:
        shared = client.scatter(study, broadcast=True)
        futures = [
            client.submit(run_batch, shared, batch, retries=2, pure=False)
            for batch in batches(study.samples, count)
        ]
        samples = []
        for future in as_completed(futures):
            done = future.result()
            samples += done
            if on_done:
                on_done(len(done))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    samples.sort(key=lambda s: s.index)
    return DispersionResult(study, samples, engine, count, clock.perf_counter() - start)


def statistics(values: np.ndarray) -> dict[str, float]:
    """Mean, SD (ddof 1), the percentiles of :data:`PERCENTILES` (numpy's linear interpolation), max."""
    if values.size == 0:
        return {}
    out = {"mean": float(values.mean()), "sd": float(values.std(ddof=1)) if values.size > 1 else 0.0}
    out |= {k: float(np.percentile(values, q)) for k, q in PERCENTILES.items()}
    out["max"] = float(values.max())
    return out


def rank_correlations(result: DispersionResult, assumption: str, output: str) -> list[float | None]:
    """Spearman rank correlation of each input with the output's peaks (None where an input or the output
    does not vary)."""
    from scipy.stats import spearmanr

    y = result.values(assumption, output)
    x = result.inputs()
    out: list[float | None] = []
    for j in range(x.shape[1]):
        if y.size < 3 or np.ptp(x[:, j]) == 0 or np.ptp(y) == 0:
            out.append(None)
        else:
            out.append(float(spearmanr(x[:, j], y).statistic))
    return out


def make_study(
    case: Case,
    vary: Sequence[str],
    *,
    samples: int | None,
    seed: int | None,
    assumptions: Sequence[str] | None = None,
    options: ModelOptions | None = None,
    overrides: dict | None = None,
) -> Study:
    """Check a study's request against its case and return it.

    `vary`, `samples` and `seed` from the command line win over the case file's ``[dispersion]`` table
    (``samples``, ``seed``, ``vary = ["FIELD=DIST(A, B)", ...]``), field by field for `vary`.
    """
    case.require_signals()
    table = case.dispersion
    document = case.to_document()
    variations: dict[str, Variation] = {}
    for text in [*table.vary, *vary]:  # the command line last: it wins
        variation = parse_variation(text, document)
        variations.pop(variation.field, None)
        variations[variation.field] = variation
    samples = (table.samples or 100) if samples is None else samples
    seed = (table.seed or 0) if seed is None else seed
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise InputError("samples", f"must be an integer >= 1; got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError("seed", f"must be an integer >= 0; got {seed!r}")
    available = case.assumptions()
    chosen = tuple(assumptions or available)
    for a in chosen:
        if a not in available:
            raise InputError(
                "assumption", f"{a!r} is not available for {case.name}; allowed: {', '.join(available)}"
            )
    if len(set(chosen)) != len(chosen):
        raise InputError("assumption", "each assumption once")
    return Study(
        case_name=case.name,
        source=case.source,
        document=document,
        variations=tuple(variations.values()),
        assumptions=chosen,
        options=options or ModelOptions(),
        samples=samples,
        seed=seed,
        overrides=dict(overrides or {}),
    )


def output_units(case: Case) -> dict[str, str]:
    """Output name -> unit of every peak a sample records (the per-slice quantities' worst-slice too)."""
    system = case.require_system()
    units = dict(units_of(case.require_signals(), [a.station for a in system.attachments]))
    for prefix in CAUSAL_OUTPUTS:
        if prefix not in units:
            units[prefix] = next(u for name, u in units.items() if name.startswith(f"{prefix}_"))
    return units
