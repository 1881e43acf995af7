"""One sample of a dispersion study: its case drawn and built, each law's models (cached per system in each
worker process), its transients on the study's route, its peaks; a batch of them; their records as a
study's saved parts hold them (:mod:`response.study.dispersion` runs them)."""

from __future__ import annotations

import collections
import dataclasses
import functools
import json
import time as clock
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from modal_model import Case, InputError
from modal_model.case import case_from_document
from modal_model.models import torsion_model
from modal_model.statespace.model import TorsionStateSpace
from modal_model.statespace.outputs import names_of
from modal_model.statespace.projection import krylov_reduce

from ..compare import CAUSAL_OUTPUTS, Settings
from ..lifted import LiftedTransient
from ..signals import Chug
from ..threads import one_thread
from ..transient import modal_transient
from .variations import STIFFNESS_SCALE

if TYPE_CHECKING:
    from .dispersion import Study


@dataclass(frozen=True)
class Sample:
    """One sample's inputs (in the variations' units) and peaks: assumption -> output -> peak |y| (SI);
    `states`: the order each assumption's model ran with; `exact`: a checked sample's exact-route peaks;
    `fell_back`: the assumptions whose reduced model its passivity certificate did not pass, which ran
    their full model instead."""

    index: int
    inputs: tuple[float, ...]
    peaks: dict[str, dict[str, float]]
    error: str | None
    seconds: float
    states: dict[str, int] = field(default_factory=dict)
    exact: dict[str, dict[str, float]] | None = None
    fell_back: tuple[str, ...] = ()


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
    """A model ready to run: output names, its transient from rest, the slices of each per-slice quantity
    and its number of states."""

    outputs: tuple[str, ...]
    transient: object  # simulate(u, h) -> (N, outputs)
    slices: dict[str, list[str]]
    states: int


#: The per-part quantities whose worst part a sample records too (the worst slice, the worst section).
PART_PEAKS = (*CAUSAL_OUTPUTS, "section_torque")


def _runner(model: TorsionStateSpace, transient) -> _Runner:
    slices = {}
    for key in PART_PEAKS:
        try:
            names = names_of(model.outputs, key)
        except KeyError:  # no section torques asked for
            continue
        if None not in names:
            slices[key] = list(names.values())
    return _Runner(tuple(model.output_units), transient, slices, model.nstates)


class _Models:
    """One assumption's models of one system: the full one, and its runners on each route (built when
    first asked for)."""

    def __init__(self, full: TorsionStateSpace, points: tuple[float, ...]):
        self.full = full
        self.points = points
        self.fell_back = False  # whether `reduced` is the full model, its reduction not trusted

    @functools.cached_property
    def exact(self) -> _Runner:
        try:
            transient = modal_transient(self.full)
        except np.linalg.LinAlgError:  # eigenvectors too ill conditioned: the stepper's matrix exponential
            transient = self.full.stepper()
        return _runner(self.full, transient)

    @functools.cached_property
    def reduced(self) -> _Runner:
        if not self.points or self.full.modal is None:
            return self.exact
        try:
            model = krylov_reduce(self.full, np.array(self.points))
        except np.linalg.LinAlgError:  # its energy's Gram matrix not positive definite by round-off
            model = None
        if model is None or not model.settings["reduction"]["passive"]:
            self.fell_back = True  # passive by construction: a growing energy is round-off, never seen
            return self.exact
        arrays = (np.asarray(x) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D))
        return _runner(model, LiftedTransient(*arrays))


#: The models of the last few distinct systems, per law, per worker process. A sample that changes only
#: [chug] (frequency, amplitude, ...), or only fields the law's model does not depend on (the temperature
#: of the elastic law), reuses its system's models.
_MODELS: collections.OrderedDict[str, _Models] = collections.OrderedDict()
_CACHE_SIZE = 16


def _without(document: dict, fields: tuple[str, ...]) -> dict:
    """`document` without the dotted `fields` (copies of the tables on the way)."""
    document = dict(document)
    for dotted in fields:
        *parents, leaf = dotted.split(".")
        table = document
        for key in parents:
            table[key] = dict(table.get(key, {}))
            table = table[key]
        table.pop(leaf, None)
    return document


def _model(study: Study, document: dict, case: Case, factor: float, assumption: str) -> _Models:
    """`assumption`'s models of the sample's system (`case`, read from `document`), from the cache when a
    sample before had the same system, as far as this law's model can tell."""
    ignored = ("chug", *study.ignored.get(assumption, ()))
    key = json.dumps(
        [_without(document, ignored), factor, assumption, repr(study.options), study.case_name, study.source,
         study.points.get(assumption)],
        sort_keys=True,
        default=str,
    )  # fmt: skip
    if key in _MODELS:
        _MODELS.move_to_end(key)
        return _MODELS[key]
    if factor != 1.0:
        case = _scaled_vehicle(case, factor)
    full = torsion_model(case, assumption, study.options)
    model = _MODELS[key] = _Models(full, study.points.get(assumption, ()))
    while len(_MODELS) > _CACHE_SIZE:
        _MODELS.popitem(last=False)
    return model


def peaks_of(runner: _Runner, torque: np.ndarray, step: float) -> dict[str, float]:
    """Peak |y| of every output, and for each per-slice quantity the worst slice's."""
    y = runner.transient.simulate(torque, step)  # from rest: the transient is reusable
    values = {name: float(v) for name, v in zip(runner.outputs, np.abs(y).max(axis=0), strict=True)}
    for prefix, names in runner.slices.items():
        values[prefix] = max(values[n] for n in names)
    return values


def run_sample(study: Study, index: int, seed: np.random.SeedSequence) -> Sample:
    """Draw sample `index`, build its case and run it; a failure is recorded, not raised."""
    start = clock.perf_counter()
    rng = np.random.default_rng(seed)
    inputs = tuple(v.sample(rng) for v in study.variations)
    peaks, states, exact, error, fell_back = {}, {}, None, None, []
    try:
        document = dict(study.document)  # each variation copies the tables it changes
        factor = 1.0
        for variation, value in zip(study.variations, inputs, strict=True):
            variation.write(document, value)
            if variation.field == STIFFNESS_SCALE:
                factor = value
        case = case_from_document(study.case_name, study.source, document)  # once: its checks, its chug
        values = case.chug | study.overrides
        duration, step = values.pop("duration", Settings().duration), values.pop("step", Settings().step)
        torque = Chug(**values).torque(np.arange(0.0, duration + 0.5 * step, step))
        for assumption in study.assumptions:
            model = _model(study, document, case, factor, assumption)
            runner = model.exact if study.route == "exact" else model.reduced
            if model.fell_back:
                fell_back.append(assumption)
            peaks[assumption] = peaks_of(runner, torque, step)
            states[assumption] = runner.states
        if index in study.checked:
            exact = {
                a: peaks_of(_model(study, document, case, factor, a).exact, torque, step)
                for a in study.assumptions
            }
    except (InputError, np.linalg.LinAlgError, ValueError, ArithmeticError) as exc:
        peaks, states, exact, error, fell_back = {}, {}, None, str(exc), []
    return Sample(index, inputs, peaks, error, clock.perf_counter() - start, states, exact, tuple(fell_back))


def run_batch(study: Study, indices: Sequence[int]) -> list[Sample]:
    """One task: the samples `indices` (seeds from the study, so any batch gives the same samples), with one
    native thread whichever process runs it (:mod:`response.threads`)."""
    with one_thread():
        return [run_sample(study, k, study.seed_of(k)) for k in indices]


def sample_record(sample: Sample) -> dict:
    """A sample as JSON values (a saved batch, :mod:`response.study.study_parts`); exact for every float."""
    return dataclasses.asdict(sample) | {"inputs": list(sample.inputs)}


def sample_from_record(record: dict) -> Sample:
    tuples = {"inputs": tuple(record["inputs"]), "fell_back": tuple(record.get("fell_back", ()))}
    return Sample(**(record | tuples))
