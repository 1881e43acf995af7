"""Dispersion (Monte Carlo) studies of the chug response, run on Dask.

A study varies case-file fields (:mod:`response.study.variations`), and for each sample builds the case from a
copy of its TOML document with the sampled values written in (so a sampled value passes the same checks as
one in a case file), builds every assumption's full state-space model, runs the chug transient and records
the peak |y| of every output.

Two routes (:data:`ROUTES`):

* ``exact``: the full model's modal transient (:mod:`response.transient`, equal to the FMU runtime's ZOH
  stepper to 1e-12).
* ``reduced`` (the default): every law's model is reduced per sample by rational Krylov from structured
  solves (:mod:`modal_model.statespace.projection`), its interpolation points taken once from the law's
  nominal model: a few dozen condensed solves of the dynamic stiffness instead of the first-order
  eigendecomposition (the prony law's 704 states, of which 520 are Maxwell branch states; 184 for the elastic
  law), and a model of 44 to 88 states whose transient is the lifted ZOH recursion (:mod:`response.lifted`, no
  eigendecomposition at all). The full model's first-order matrix is never built on this route. A reduced
  model that its passivity certificate does not pass (never seen; the projection is passive) runs exact. The
  reduction's error is measured, not assumed: `check` samples, spread over the study, run on both routes, and
  the largest relative peak difference per output is the study's record against its `tolerance`.

Reproducibility: sample k draws its values from its own generator, ``SeedSequence(seed).spawn(N)[k]``, in
the order the variations are given, and runs with one native thread on every engine, so a sample's inputs
and results do not depend on the engine, the batch or the number of workers. The batches depend on the
number of samples only, which lets a study saved batch by batch (:mod:`response.study.study_parts`) resume on
any engine. Engines: ``synchronous`` (in this process, the reference), ``local`` (an embedded
``dask.distributed.LocalCluster``, one single-threaded worker process per core) or the address of an existing
Dask scheduler. One task per batch; a lost worker's batch is run again by Dask.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
import re
import socket
import time as clock
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from urllib.parse import urlsplit

import numpy as np

from modal_model import Case, InputError, tool_version
from modal_model.case.chug import chug_values
from modal_model.errors import require
from modal_model.models import ModelOptions, torsion_model
from modal_model.statespace.outputs import output_units as units_of
from modal_model.statespace.projection import BAND_HZ, interpolation_points
from modal_model.statespace.reduction import NONE
from modal_model.statespace.sections import vehicle_sections

from ..compare import CAUSAL_OUTPUTS
from .samples import PART_PEAKS, Sample, run_batch, sample_from_record, sample_record
from .study_parts import PartStore
from .variations import Variation, grain_geometry_fields, ignored_fields, parse_variation

#: The routes a study's samples run on.
ROUTES = {
    "reduced": "every law's model reduced per sample by rational Krylov from structured solves",
    "exact": "every sample's full model",
}
#: Samples run on both routes by default, and the largest relative peak difference allowed.
DEFAULT_CHECK = 5
DEFAULT_TOLERANCE = 1e-4
#: Percentiles of the summary: the 99.87th is the one-sided 3-sigma load.
PERCENTILES = {"p50": 50.0, "p95": 95.0, "p99": 99.0, "p99_87": 99.87}
#: A study's batches: about 32 of them (load balance on a few workers against task overhead), at most 50
#: samples each; their size depends on the number of samples only, so a saved study resumes on any engine.
BATCHES = 32
BATCH_LIMIT = 50
#: How long a Dask scheduler's address may take to answer [s].
SCHEDULER_TIMEOUT = 5


def batches(samples: int) -> list[list[int]]:
    """The study's batches of sample indices (:data:`BATCHES`)."""
    size = max(1, min(BATCH_LIMIT, math.ceil(samples / BATCHES)))
    return [list(range(k, min(k + size, samples))) for k in range(0, samples, size)]


@dataclass(frozen=True, eq=False, kw_only=True)
class Study:
    """What a study runs (result object of :func:`make_study`): picklable, sent once to every worker.

    Attributes
    ----------
    case_name, source : str
        The case (name, and where it came from: relative paths inside it are resolved from there).
    document : dict
        The case's TOML document; each sample changes a copy.
    variations : tuple of Variation
    assumptions : tuple of str
    options : ModelOptions
        How each sample's full models are built (never reduced: the route decides).
    samples, seed : int
    overrides : dict
        Chug and run values from the command line (SI), applied to every sample after its document.
    route : str
        A key of :data:`ROUTES`.
    check : int
        Samples also run on the exact route (reduced route only; default :data:`DEFAULT_CHECK`, at most
        the samples).
    tolerance : float
        The largest relative peak difference the check allows.
    points : dict
        Assumption -> the Krylov interpolation points [rad/s] of the reduced route (laws with internal
        states only), from the nominal model.
    ignored : dict
        Assumption -> the varied fields its model does not depend on (one model for all their values,
        :func:`~response.study.variations.ignored_fields`).
    grain : str or None
        The grain's mesh over the samples ("one mesh, rescaled", or which fields rebuild it), for a grain
        that is one body; None for the slices.
    units : dict
        Output name -> unit of every peak a sample records (:func:`output_units`).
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
    route: str = "reduced"
    check: int = DEFAULT_CHECK
    tolerance: float = DEFAULT_TOLERANCE
    points: dict[str, tuple[float, ...]] = field(default_factory=dict)
    ignored: dict[str, tuple[str, ...]] = field(default_factory=dict)
    grain: str | None = None
    units: dict[str, str] = field(default_factory=dict)

    def seed_of(self, index: int) -> np.random.SeedSequence:
        """Sample `index`'s seed: ``SeedSequence(seed).spawn(N)[index]``, made directly (spawn key)."""
        return np.random.SeedSequence(self.seed, spawn_key=(index,))

    @functools.cached_property
    def checked(self) -> frozenset[int]:
        """The samples run on both routes: `check` of them, evenly spread over the study."""
        if self.route != "reduced" or self.check == 0:
            return frozenset()
        spread = np.linspace(0, self.samples - 1, min(self.check, self.samples)).round()
        return frozenset(int(k) for k in spread)

    def fingerprint(self) -> dict:
        """Everything that decides the study's samples (what ``--resume`` checks), as JSON values."""
        return {
            "lvtorsion": tool_version(),
            "case": self.case_name,
            "document": json.loads(json.dumps(self.document, default=str)),
            "variations": [v.describe() for v in self.variations],
            "assumptions": list(self.assumptions),
            "options": repr(self.options),
            "samples": self.samples,
            "seed": self.seed,
            "overrides": dict(sorted(self.overrides.items())),
            "route": self.route,
            "check": sorted(self.checked),
            "tolerance": self.tolerance,
            "batches": len(batches(self.samples)),
        }


@dataclass(frozen=True)
class RouteCheck:
    """The reduced route's measured error (result object): the largest relative peak difference from the
    exact route over the checked samples, per assumption and output, and where the largest one is."""

    samples: tuple[int, ...]
    tolerance: float
    difference: dict[str, dict[str, float]]
    worst: tuple[float, int, str, str] | None  # (difference, sample, assumption, output)

    @property
    def within(self) -> bool:
        return self.worst is None or self.worst[0] <= self.tolerance


def _relative(reduced: float, exact: float) -> float:
    return abs(reduced - exact) / exact if exact > 0 else abs(reduced - exact)


@dataclass(frozen=True, eq=False)
class DispersionResult:
    """A finished study (result object): its samples in index order and how it ran (`resumed`: the samples
    read back from an earlier run)."""

    study: Study
    samples: list[Sample]
    engine: str
    workers: int
    seconds: float
    resumed: int = 0

    @property
    def failed(self) -> list[Sample]:
        return [s for s in self.samples if s.error is not None]

    @property
    def ran(self) -> int:
        """The samples run in this run (not read back)."""
        return self.study.samples - self.resumed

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

    def states(self, assumption: str) -> tuple[int, int] | None:
        """The fewest and most states the assumption's models ran with."""
        counts = [s.states[assumption] for s in self.samples if s.error is None]
        return (min(counts), max(counts)) if counts else None

    def check(self) -> RouteCheck | None:
        """The reduced route's measured error; None on the exact route."""
        if self.study.route != "reduced":
            return None
        checked = [s for s in self.samples if s.exact is not None]
        difference: dict[str, dict[str, float]] = {}
        worst = None
        for s in checked:
            for assumption, exact in s.exact.items():
                entry = difference.setdefault(assumption, {})
                for output, value in exact.items():
                    d = _relative(s.peaks[assumption][output], value)
                    entry[output] = max(entry.get(output, 0.0), d)
                    if worst is None or d > worst[0]:
                        worst = (d, s.index, assumption, output)
        return RouteCheck(tuple(s.index for s in checked), self.study.tolerance, difference, worst)


def _engine(scheduler: str, workers: int | None):
    """(client, cluster, workers, description) of a Dask engine."""
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler == "local":
        count = workers or os.cpu_count() or 1
        # Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which also turns off glibc's
        # dynamic mmap threshold: every array above 128 kB is then mapped, faulted in and unmapped again,
        # and a README-study sample took 85 ms in a worker against 62 ms in this process (the variable alone
        # in a plain process, two alternated runs: 63 -> 75 ms). Unset here. The statistical profiler is
        # off too: nothing here reads it (no measurable effect, repeated). Logs: CRITICAL only, since a
        # task's failure reaches the study through its future; what the workers log at ERROR is shutdown
        # races (a heartbeat to the closing scheduler, with a traceback).
        worker_settings = {
            "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
            "distributed.worker.profile.enabled": False,
        }
        with dask.config.set(worker_settings):
            cluster = LocalCluster(
                n_workers=count, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=50
            )
        return Client(cluster), cluster, count, f"dask LocalCluster ({count} worker processes)"
    try:
        client = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT}s")
    except (OSError, TimeoutError) as exc:
        raise _unreachable(scheduler, exc) from None
    count = len(client.scheduler_info()["workers"])
    return client, None, count, f"dask scheduler {scheduler} ({count} workers)"


def _unreachable(scheduler: str, exc: Exception) -> InputError:
    return InputError("--scheduler", f"cannot reach the Dask scheduler at {scheduler}: {exc}")


def _listening(scheduler: str) -> None:
    """Refuse a ``tcp://`` scheduler's address where nothing listens, at once: Dask's client retries a
    refused connection for its whole timeout, and only once the study is made."""
    address = urlsplit(scheduler)
    if address.scheme == "tcp" and address.hostname and address.port:
        try:
            socket.create_connection((address.hostname, address.port), timeout=SCHEDULER_TIMEOUT).close()
        except OSError as exc:
            raise _unreachable(scheduler, exc) from None


def check_engine(scheduler: object, workers: object) -> None:
    """Refuse an engine :func:`run_study` cannot run on, before any work: :func:`_engine_form`'s, and a TCP
    address nothing listens at (one probe connection: the scheduler logs it as closed before its
    handshake)."""
    _engine_form(scheduler, workers)
    _listening(scheduler)


def _engine_form(scheduler: object, workers: object) -> None:
    """Refuse a scheduler that is none of synchronous, local or a Dask address, and workers for anything
    but the embedded local cluster (a scheduler has its own)."""
    if not isinstance(scheduler, str) or (
        scheduler not in ("synchronous", "local") and not re.match(r"^(tcp|tls|inproc|ucx)://", scheduler)
    ):
        raise InputError("--scheduler", f"expected synchronous, local or tcp://HOST:PORT; got {scheduler!r}")
    if workers is not None and scheduler != "local":
        raise InputError(
            "--workers", "sets the embedded local cluster's size; the scheduler given has its own workers"
        )
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError("--workers", f"must be an integer >= 1; got {workers!r}")


def run_study(
    study: Study,
    scheduler: str = "local",
    workers: int | None = None,
    on_done: Callable[[int, bool], None] | None = None,
    store: PartStore | None = None,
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
        Called with the number of samples of each finished batch and False (progress), and first with
        those of the batches read back from `store` and True.
    store : PartStore, optional
        Where each finished batch is saved as it completes, and the batches already saved are read from
        (they are not run again).
    """
    require(study, Study, "study", "make_study's result")
    _engine_form(scheduler, workers)  # an address nothing listens at: Dask's client refuses it (below)
    start = clock.perf_counter()
    saved = store.saved() if store is not None else {}
    samples = [sample_from_record(r) for records in saved.values() for r in records]
    resumed = len(samples)
    todo = [(k, batch) for k, batch in enumerate(batches(study.samples)) if k not in saved]
    if on_done and samples:
        on_done(len(samples), True)

    def finished(k: int, done: list[Sample]) -> None:
        if store is not None:
            store.save(k, [sample_record(s) for s in done])
        samples.extend(done)
        if on_done:
            on_done(len(done), False)

    if scheduler == "synchronous":
        if store is not None:
            store.begin()
        for k, batch in todo:
            finished(k, run_batch(study, batch))
        engine, count = "synchronous", 1
    else:
        from dask.distributed import as_completed

        client, cluster, count, engine = _engine(scheduler, workers)
        try:
            if store is not None:
                store.begin()
            shared = client.scatter(study, broadcast=True)
            futures = {client.submit(run_batch, shared, batch, retries=2, pure=False): k for k, batch in todo}
            for future in as_completed(futures):
                finished(futures[future], future.result())
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    samples.sort(key=lambda s: s.index)
    return DispersionResult(study, samples, engine, count, clock.perf_counter() - start, resumed)


def run_dispersion(
    case: Case,
    vary: Sequence[str] = (),
    *,
    samples: int | None = None,
    seed: int | None = None,
    assumptions: Sequence[str] | None = None,
    options: ModelOptions | None = None,
    overrides: dict | None = None,
    route: str = "reduced",
    check: int | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
    scheduler: str = "local",
    workers: int | None = None,
) -> DispersionResult:
    """The Monte Carlo study ``lvtorsion dispersion`` runs, in one call: :func:`make_study` then
    :func:`run_study` (nothing saved on the way; :func:`~response.study.dispersion_report.write_dispersion`
    writes its files).

    Parameters
    ----------
    case : Case
    vary : sequence of str
        ``"FIELD=DIST(A, B)"`` each, as ``--vary``, with units: ``"propellant.shear_modulus=uniform(150 psi,
        250 psi)"``, ``"chug.frequency=normal(40 Hz, 2 Hz)"``; added to the case's ``[dispersion] vary``.
    samples, seed : int, optional
        Default: the case's ``[dispersion]``, else 100 and 0.
    assumptions : sequence of str, optional
        Default: every law the case has data for.
    options : ModelOptions, optional
        How each sample's models are built (never reduced: `route` decides).
    overrides : dict, optional
        Chug and run values for every sample (``{"frequency": "38 Hz", "duration": "1 s"}``: the keys of
        ``[chug]``, numbers in SI or with units).
    route : {"reduced", "exact"}
    check : int, optional
        Samples also run on the exact route (reduced route).
    tolerance : float
        The largest relative peak difference the check allows.
    scheduler : str
        "synchronous", "local" (a LocalCluster) or a Dask scheduler address.
    workers : int, optional
        The local cluster's worker processes.

    Returns
    -------
    DispersionResult
    """
    check_engine(scheduler, workers)  # before the nominal models are built
    study = make_study(
        case, vary, samples=samples, seed=seed, assumptions=assumptions, options=options, overrides=overrides,
        route=route, check=check, tolerance=tolerance,
    )  # fmt: skip
    return run_study(study, scheduler, workers)


def statistics(values: np.ndarray) -> dict[str, float]:
    """Mean, SD (ddof 1), the percentiles of :data:`PERCENTILES` (numpy's linear interpolation), max.

    Parameters
    ----------
    values : numpy.ndarray
        One peak per sample (:meth:`DispersionResult.values`).

    Returns
    -------
    dict
        ``mean``, ``sd``, ``p50``, ``p95``, ``p99``, ``p99_87``, ``max``; empty for no values.
    """
    try:
        values = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError("values", f"must be numbers, one peak per sample; got {values!r}") from None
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
    vary: Sequence[str] = (),
    *,
    samples: int | None = None,
    seed: int | None = None,
    assumptions: Sequence[str] | None = None,
    options: ModelOptions | None = None,
    overrides: dict | None = None,
    route: str = "reduced",
    check: int | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
) -> Study:
    """Check a study's request against its case and return it.

    `vary`, `samples` and `seed` from the command line win over the case file's ``[dispersion]`` table
    (``samples``, ``seed``, ``vary = ["FIELD=DIST(A, B)", ...]``), field by field for `vary`. `options`
    must not reduce (the route does): their reduction is set to none. The reduced route's interpolation
    points come from each law's nominal model.

    Parameters
    ----------
    case : Case
    vary : sequence of str
        ``"FIELD=DIST(A, B)"`` each, with units (:func:`run_dispersion`).
    samples, seed : int or None
        None: the case's ``[dispersion]``, else 100 and 0.
    assumptions, options, overrides, route, check, tolerance
        As :func:`run_dispersion`'s.

    Returns
    -------
    Study
    """
    require(case, Case, "case", "a Case (load_case)")
    if route not in ROUTES:
        raise InputError("route", f"must be one of {', '.join(ROUTES)}; got {route!r}")
    if check is not None and (isinstance(check, bool) or not isinstance(check, int) or check < 0):
        raise InputError("--check", f"must be an integer >= 0; got {check!r}")
    if not (isinstance(tolerance, float | int) and 0.0 < tolerance < 1.0):
        raise InputError("--tolerance", f"must be a relative difference in (0, 1); got {tolerance!r}")
    case.require_signals()
    table = case.dispersion
    document = case.to_document()
    variations: dict[str, Variation] = {}
    vary = [vary] if isinstance(vary, str) else vary  # one variation given on its own
    if not (isinstance(vary, list | tuple) and all(isinstance(v, str) for v in vary)):
        raise InputError("--vary", f"must be a list of 'FIELD=DIST(A, B)' strings; got {vary!r}")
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
    if route == "exact":
        check = 0  # nothing to compare: every sample is exact
    elif check is None:
        check = min(DEFAULT_CHECK, samples)
    elif check > samples:
        raise InputError("--check", f"at most the number of samples ({samples}); got {check}")
    options = dataclasses.replace(options or ModelOptions(), reduction=NONE)  # the route reduces
    varied = tuple(variations.values())
    points = {}
    if route == "reduced":
        for assumption in chosen:
            nominal = torsion_model(case, assumption, options)
            if nominal.modal is not None:
                points[assumption] = tuple(float(w) for w in interpolation_points(nominal, BAND_HZ))
    return Study(
        case_name=case.name,
        source=case.source,
        document=document,
        variations=varied,
        assumptions=chosen,
        options=options,
        samples=samples,
        seed=seed,
        overrides=chug_values(overrides or {}, "overrides"),
        route=route,
        check=check,
        tolerance=float(tolerance),
        points=points,
        ignored={a: ignored_fields(case, varied, a) for a in chosen},
        grain=_grain_mesh_note(case, varied),
        units=output_units(case, options),
    )


def _grain_mesh_note(case: Case, varied) -> str | None:
    """What the samples do with the grain's mesh (said in the report and summary.json)."""
    system = case.system
    if system is None or system.coupling_model == "slices":
        return None
    rebuilt = grain_geometry_fields(varied)
    if rebuilt:
        return f"meshed again for every sample: {', '.join(rebuilt)} change the grain's geometry"
    return "one mesh for every sample, its modes rescaled to each sample's modulus and density (exact)"


def output_units(case: Case, options: ModelOptions) -> dict[str, str]:
    """Output name -> unit of every peak a sample records (the per-part quantities' worst part too)."""
    system = case.require_system()
    sections = vehicle_sections(case.vehicle, case.damping) if options.section_torques else ()
    units = dict(units_of(options.signals(case), [a.station for a in system.attachments], sections))
    for prefix in PART_PEAKS if sections else CAUSAL_OUTPUTS:
        if prefix not in units:
            units[prefix] = next(u for name, u in units.items() if name.startswith(f"{prefix}_"))
    return units
