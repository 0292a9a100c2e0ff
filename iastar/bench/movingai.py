"""The Moving AI suite: A* checked against every optimal length, IA* and Theta* beside it.

For each ``X.map`` with an ``X.map.scen`` in the folder, every scenario (or a
spread sample with ``--limit``) runs A* without corner cutting (the benchmark's
rule, docs/ALGORITHM.md §5), IA* with the paper's settings and Theta*; with
``--with-taut`` also "IA* + taut" and "IA* + taut + repair" (:data:`TAUT_VARIANTS`). A*'s length
must equal the scenario's optimal length within the tolerance of
:func:`tolerances` (1e-3, or half a unit of the last digit the file prints,
whichever is larger: the older hog2 files print 6 significant digits or fixed
2 decimals, see the folder's README). IA* and Theta* are reported as length
ratio to the optimum, turns, turning angle, nodes expanded and time, per map
and per bucket.

References
----------
N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012,
DOI 10.1109/TCIAIG.2012.2197681; Processes 2024, 12(5), 855 (IA*).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from iastar.bench.compare import mean, mean_change, paired
from iastar.bench.paper_data import ABSTRACT_CLAIMS, MEASURE_TITLES, format_change
from iastar.bench.records import MapSource, Query, RunRecord, Variant, cell
from iastar.bench.runner import Execution
from iastar.bench.suite import BenchConfig, Suite, SuiteOutput, SuitePlan, register
from iastar.bench.tables import Table, Value

ABSOLUTE_TOLERANCE = 1e-3
"""The strict tolerance of the folder's README, for files that print enough digits."""

TIME_BUDGET_S = 300.0
"""The wall-time target for the 12 bundled maps with three algorithms on two workers."""

VARIANTS: tuple[Variant, ...] = (
    Variant("A*", "astar", (("corner_cutting", False),)),
    Variant("IA*", "ia-star"),
    Variant("Theta*", "theta-star"),
)
"""A* under the benchmark's rule (no corner cutting), IA* as the paper runs it, Theta*."""

TAUT_VARIANTS: tuple[Variant, ...] = (
    Variant("IA* + taut", "ia-star", (("smoothing", "taut"),)),
    Variant("IA* + taut + repair", "ia-star", (("smoothing", "taut"), ("route", "repair"))),
)
"""Options beyond the paper: the taut smoothing, then the route repair as well.

The Moving AI suite runs them only when asked (``BenchConfig.taut``, ``--with-taut``):
on its long paths the taut smoothing costs about 20 times the search, so the whole
folder takes a while; a ``--limit`` sample is the quick look.
"""

LENGTH_BANDS: tuple[tuple[float, float], ...] = (
    (0, 16),
    (16, 64),
    (64, 128),
    (128, 256),
    (256, 512),
    (512, 1024),
    (1024, math.inf),
)
"""Optimal-length bands (metres) that group the buckets in the Markdown table."""


def discover(folder: Path) -> list[tuple[Path, Path]]:
    """Every ``X.map`` in ``folder`` that has an ``X.map.scen`` beside it, sorted by name.

    Returns an empty list when the folder does not exist.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return []
    pairs = []
    for map_path in sorted(folder.glob("*.map"), key=lambda p: p.name.lower()):
        scen = map_path.with_name(map_path.name + ".scen")
        if scen.is_file():
            pairs.append((map_path, scen))
    return pairs


def printed_lengths(scen_path: Path) -> list[str]:
    """The optimal-length field of each scenario line, exactly as printed (file order)."""
    tokens: list[str] = []
    text = scen_path.read_text(encoding="utf-8", errors="replace")
    for line in text.splitlines()[1:]:  # line 1 is "version x"
        fields = line.split()
        if len(fields) >= 9:
            tokens.append(fields[8])
    return tokens


def tolerances(tokens: Sequence[str]) -> list[float]:
    """The comparison tolerance of each printed optimal length.

    A file whose every value has the same number of decimals prints fixed point
    (``3.82842712``, or ``244.95`` in ``AR0011SR``): its last digit is ``10**-d``.
    Otherwise it prints 6 significant digits with trailing zeros dropped
    (``4.24264``, ``2076``): the last digit is ``10**(floor(log10 v) - 5)``. The
    tolerance is the larger of :data:`ABSOLUTE_TOLERANCE` and half that digit
    (with a hair of slack for the float conversion).

    Examples
    --------
    >>> tolerances(["3.82842712", "1.00000000"])
    [0.001, 0.001]
    >>> [round(t, 6) for t in tolerances(["4.24264", "2076", "1234.57"])]
    [0.001, 0.005, 0.005]
    >>> [round(t, 6) for t in tolerances(["244.95", "12.00"])]
    [0.005, 0.005]
    """
    decimals = [len(t.split(".")[1]) if "." in t else 0 for t in tokens]
    fixed = bool(decimals) and len(set(decimals)) == 1
    result: list[float] = []
    for token, places in zip(tokens, decimals, strict=True):
        value = abs(float(token))
        if fixed:
            digit = 10.0**-places
        elif value > 0:
            digit = 10.0 ** (math.floor(math.log10(value)) - 5)
        else:
            digit = 0.0
        result.append(max(ABSOLUTE_TOLERANCE, 0.5 * digit * (1 + 1e-6)))
    return result


def spread(count: int, limit: int | None) -> list[int]:
    """``limit`` indices spread evenly over ``range(count)`` (all of them if no limit).

    Examples
    --------
    >>> spread(10, 3)
    [0, 4, 9]
    >>> spread(4, None)
    [0, 1, 2, 3]
    """
    if limit is None or limit >= count:
        return list(range(count))
    if limit <= 0:
        return []
    if limit == 1:
        return [count // 2]
    return sorted({round(i * (count - 1) / (limit - 1)) for i in range(limit)})


def scenario_queries(
    suite: str,
    map_path: Path,
    scen_path: Path,
    map_index: int,
    variants: tuple[Variant, ...],
    limit: int | None,
    *,
    repeats: int = 1,
    skip_trivial: bool = False,
    family: str = "movingai",
) -> list[Query]:
    """One query per scenario (or a spread sample), with its optimal length and tolerance.

    Raises
    ------
    maps.MapFormatError
        The scenario file does not parse.
    """
    scenarios = _load_scenarios(scen_path)
    tokens = printed_lengths(scen_path)
    if len(tokens) == len(scenarios):
        tols = tolerances(tokens)
    else:  # our quick field reader disagrees with the parser: fall back to the strict rule
        tols = [ABSOLUTE_TOLERANCE] * len(scenarios)
    indices = [
        i for i in range(len(scenarios)) if not (skip_trivial and scenarios[i].optimal_length == 0)
    ]
    chosen = [indices[j] for j in spread(len(indices), limit)]
    name = map_path.name.removesuffix(".map")
    source = MapSource("file", str(map_path))
    queries = []
    for index in chosen:
        scenario = scenarios[index]
        queries.append(
            Query(
                suite=suite,
                source=source,
                map_name=name,
                map_index=map_index,
                query_index=index,
                label=f"scenario {index}",
                start=cell(scenario.start),
                goal=cell(scenario.goal),
                variants=variants,
                repeats=repeats,
                extra={
                    "family": family,
                    "bucket": int(scenario.bucket),
                    "optimal_length": float(scenario.optimal_length),
                    "tolerance": tols[index],
                },
            )
        )
    return queries


def _load_scenarios(path: Path) -> list[Any]:
    import maps

    loader: Callable[[Path], Sequence[Any]] | None = getattr(maps, "load_scenarios", None)
    if loader is None:  # not re-exported yet: the format module has it
        from maps import movingai as reader

        loader = reader.load_scenarios
    return list(loader(path))


def build(config: BenchConfig) -> SuitePlan:
    """Every scenario of every map in ``--dir`` (or ``--limit`` per map, spread over buckets).

    Raises
    ------
    FileNotFoundError
        The folder holds no ``.map`` with a ``.map.scen`` beside it.
    """
    pairs = discover(config.movingai_dir)
    if not pairs:
        raise FileNotFoundError(
            f"no .map files with a .map.scen beside them in {config.movingai_dir}; "
            "pass --dir FOLDER (the repository ships 12 maps in benchmarks/movingai; "
            "`iastar maps fetch movingai SET` downloads whole sets)."
        )
    variants = variants_for(config)
    queries: list[Query] = []
    for map_index, (map_path, scen_path) in enumerate(pairs):
        queries.extend(
            scenario_queries(
                "movingai",
                map_path,
                scen_path,
                map_index,
                variants,
                config.limit,
                repeats=config.repeats_or(1),
            )
        )
    scope = "every scenario" if config.limit is None else f"{config.limit} scenarios per map"
    note = (
        f"{len(pairs)} maps from {config.movingai_dir}, {scope}: A* without corner cutting "
        "(the benchmark's rule), IA* (k = 1, D = 0.8 cell, P per query), Theta*. record=False."
    )
    if config.taut:
        note += (
            " Also run (--with-taut): IA* + taut (smoothing='taut') and IA* + taut + repair "
            "(also route='repair')."
        )
    if config.algorithms:
        note += f" Also run (--algo, default options): {', '.join(config.algorithms)}."
    return SuitePlan(
        queries=tuple(queries),
        notes=(note,),
        context={"maps": len(pairs), "variants": variants},
    )


def variants_for(config: BenchConfig) -> tuple[Variant, ...]:
    """:data:`VARIANTS`, :data:`TAUT_VARIANTS` if asked, then one per ``--algo`` name."""
    own = {variant.algorithm for variant in VARIANTS}
    extra = tuple(Variant(name, name) for name in config.algorithms if name not in own)
    return VARIANTS + (TAUT_VARIANTS if config.taut else ()) + extra


def is_mismatch(record: RunRecord) -> bool:
    """A* found no path, or its length is off the optimum by more than the tolerance."""
    optimal = float(record.extra["optimal_length"])
    return not record.success or abs(record.length_m - optimal) > float(record.extra["tolerance"])


def _ratio(record: RunRecord) -> float | None:
    optimal = float(record.extra["optimal_length"])
    if not record.success or optimal <= 0:
        return None
    return record.length_m / optimal


def _stats_row(records: Sequence[RunRecord]) -> list[Value]:
    ratios = [r for r in (_ratio(x) for x in records) if r is not None]
    found = [r for r in records if r.success]
    times = [r.time_s for r in records if math.isfinite(r.time_s)]
    return [
        len(records),
        len(found),
        mean(ratios),
        min(ratios) if ratios else None,
        max(ratios) if ratios else None,
        mean([float(r.turns) for r in found]),
        mean([r.turn_angle_deg for r in found]),
        mean([float(r.expanded) for r in found]),
        None if not times else 1000.0 * sum(times) / len(times),
        sum(times) if times else None,
    ]


STATS_COLUMNS = (
    "scenarios",
    "found",
    "length / optimum (mean)",
    "min",
    "max",
    "turns (mean)",
    "turning angle ° (mean)",
    "expanded (mean)",
    "time ms (mean)",
    "time s (total)",
)


def tabulate(
    plan: SuitePlan, records: list[RunRecord], execution: Execution, config: BenchConfig
) -> SuiteOutput:
    """The mismatch count, the wall time, and the per-map and per-bucket tables."""
    variants: tuple[Variant, ...] = plan.context.get("variants", VARIANTS)
    astar = [r for r in records if r.variant == "A*"]
    mismatches = [r for r in astar if is_mismatch(r)]
    errors = [r for r in records if r.status == "error"]
    worst = max(
        (abs(r.length_m - r.extra["optimal_length"]) for r in astar if r.success), default=0.0
    )
    summary = [
        f"A* (no corner cutting) against the optimal lengths: {len(mismatches)} mismatches in "
        f"{len(astar):,} scenarios (largest |difference| {worst:.3g}; tolerance 1e-3, or half "
        "the last printed digit of the older files).",
    ]
    runs = len(records)
    verdict = "met" if execution.wall_s < TIME_BUDGET_S else "NOT met"
    engines = sorted({r.engine for r in records})
    summary.append(
        f"Wall time {execution.wall_s:.1f} s for {runs:,} runs ({len(plan.queries):,} scenarios × "
        f"{len(variants)} algorithms) on {execution.workers} worker(s), engine {', '.join(engines)}"
        f"; target < {TIME_BUDGET_S:.0f} s for the whole folder: {verdict}"
        + ("" if config.limit is None else " (this run used --limit, so it is not the full folder)")
        + "."
    )
    planning = sum(r.time_s for r in records if math.isfinite(r.time_s))
    summary.append(
        f"CPU time of the workers {execution.cpu_s:.1f} s (planning itself, summed over runs: "
        f"{planning:.1f} s), so an idle machine with {execution.workers} free core(s) needs at "
        f"least {execution.cpu_s / max(1, execution.workers):.0f} s; wall time above that is "
        "other work on the machine (see the load average in the header)."
    )
    if errors:
        summary.append(f"{len(errors)} runs raised an error (see results.json, extra.error).")

    per_map: list[tuple[Value, ...]] = []
    names = sorted({(r.map_index, r.map_name) for r in records})
    check_rows: list[tuple[Value, ...]] = []
    for map_index, name in names:
        on_map = [r for r in records if r.map_index == map_index]
        a = [r for r in on_map if r.variant == "A*"]
        diffs = [abs(r.length_m - r.extra["optimal_length"]) for r in a if r.success]
        check_rows.append(
            (
                name,
                len(a),
                sum(is_mismatch(r) for r in a),
                max(diffs, default=0.0),
                max((r.extra["tolerance"] for r in a), default=None),
            )
        )
        for variant in variants:
            subset = [r for r in on_map if r.variant == variant.label]
            per_map.append((name, variant.label, *_stats_row(subset)))
    for variant in variants:
        subset = [r for r in records if r.variant == variant.label]
        per_map.append(("all maps", variant.label, *_stats_row(subset)))
    check = Table(
        name="movingai_check",
        title="A* against the scenario optimal lengths, per map",
        columns=("map", "scenarios", "mismatches", "max |difference|", "max tolerance"),
        rows=tuple(check_rows),
        formats={"max |difference|": ".2g", "max tolerance": ".2g"},
    )
    maps_table = Table(
        name="movingai_maps",
        title="A*, IA* and Theta* per map",
        columns=("map", "algorithm", *STATS_COLUMNS),
        rows=tuple(per_map),
        notes=(
            "Length / optimum uses the scenario's optimal grid length (no corner cutting); "
            "IA* and Theta* paths are any-angle after smoothing or line-of-sight, so they can "
            "be shorter than the grid optimum (ratio < 1).",
        ),
        formats={"length / optimum (mean)": ".4f", "min": ".4f", "max": ".4f"},
    )
    band_rows: list[tuple[Value, ...]] = []
    for low, high in LENGTH_BANDS:
        in_band = [r for r in records if low <= r.extra["optimal_length"] < high]
        if not in_band:
            continue
        buckets = sorted({r.extra["bucket"] for r in in_band})
        label = f"[{low:g}, {high:g})" if math.isfinite(high) else f"≥ {low:g}"
        for variant in variants:
            subset = [r for r in in_band if r.variant == variant.label]
            band_rows.append(
                (label, f"{buckets[0]}–{buckets[-1]}", variant.label, *_stats_row(subset))
            )
    bands = Table(
        name="movingai_bands",
        title="Per optimal-length band (buckets grouped; every bucket is in movingai_buckets.csv)",
        columns=("optimal length (m)", "buckets", "algorithm", *STATS_COLUMNS),
        rows=tuple(band_rows),
        formats={"length / optimum (mean)": ".4f", "min": ".4f", "max": ".4f"},
    )
    grouped: dict[tuple[int, str, int], list[RunRecord]] = defaultdict(list)
    for record in records:
        grouped[(record.map_index, record.map_name, record.extra["bucket"])].append(record)
    bucket_rows = []
    for (_, name, bucket), subset in sorted(grouped.items()):
        for variant in variants:
            chosen = [r for r in subset if r.variant == variant.label]
            bucket_rows.append((name, bucket, variant.label, *_stats_row(chosen)))
    buckets_table = Table(
        name="movingai_buckets",
        title="Per map and bucket",
        columns=("map", "bucket", "algorithm", *STATS_COLUMNS),
        rows=tuple(bucket_rows),
        in_text=False,
    )
    mismatch_rows = [
        (
            r.map_name,
            r.query_index,
            str(r.start),
            str(r.goal),
            r.extra["optimal_length"],
            r.length_m if r.success else None,
            r.extra["tolerance"],
            r.status,
        )
        for r in mismatches[:50]
    ]
    claimed = [v.label for v in variants if v.label in _CLAIMED]
    tables = [check, _claims_table(records, names, claimed), maps_table, bands]
    if mismatch_rows:
        tables.append(
            Table(
                name="movingai_mismatches",
                title=f"A* mismatches (first {len(mismatch_rows)} of {len(mismatches)})",
                columns=(
                    "map",
                    "scenario",
                    "start",
                    "goal",
                    "optimal",
                    "ours",
                    "tolerance",
                    "status",
                ),
                rows=tuple(mismatch_rows),
            )
        )
    return SuiteOutput(tables=(*tables, buckets_table), summary=tuple(summary))


CLAIM_MEASURES = ("time_s", "expanded", "length_m", "turns", "turn_angle_deg")

_CLAIMED = ("IA*", "Theta*", *(v.label for v in TAUT_VARIANTS))
"""The variants the claims table sets against A*, in this order, when they ran."""


def _claims_table(
    records: list[RunRecord], names: list[tuple[int, str]], claimed: Sequence[str]
) -> Table:
    """The paper's claims tested here: IA* (and the others) against A*, the paper's average form."""
    rows: list[tuple[Value, ...]] = []
    groups: list[tuple[str, list[RunRecord]]] = [
        (name, [r for r in records if r.map_index == index]) for index, name in names
    ]
    groups.append(("all maps", records))
    for label, subset in groups:
        for variant in claimed:
            changes = [format_change(mean_change(subset, variant, "A*", m)) for m in CLAIM_MEASURES]
            rows.append((label, variant, len(paired(subset, variant, "A*", "length_m")), *changes))
    for variant in claimed:
        # Every map counts once, however many scenarios its file has.
        per_map = [
            mean(
                [
                    change
                    for _, subset in groups[:-1]
                    if (change := mean_change(subset, variant, "A*", m)) is not None
                ]
            )
            for m in CLAIM_MEASURES
        ]
        rows.append(
            ("mean of the maps", variant, len(groups) - 1, *(format_change(c) for c in per_map))
        )
    notes = [
        "The paper's form: the mean over scenarios of (X − A*) / A*, A* here without corner "
        "cutting (the benchmark's rule, so its lengths are the optima); scenarios where A* "
        "has 0 turns (or 0 length) have no defined change and are left out of that column.",
    ]
    if any(name.startswith("maze512-1-") for _, name in names):
        notes.append(
            "maze512-1-0 (12,120 of the 34,290 scenarios of the bundled folder) has 1-cell "
            "corridors: every path is the same there, so 'all maps' (per scenario) is pulled "
            "toward 0 %; 'mean of the maps' weighs every map once."
        )
    quoted = [format_change(ABSTRACT_CLAIMS[m]) for m in CLAIM_MEASURES]
    rows.append(("paper (abstract, Table 3)", "IA*", 5, *quoted))
    return Table(
        name="movingai_claims",
        title="The paper's claims on the Moving AI maps: mean change per scenario against A*",
        columns=("map", "algorithm", "scenarios", *(MEASURE_TITLES[m] for m in CLAIM_MEASURES)),
        rows=tuple(rows),
        notes=tuple(notes),
    )


def _charts(plan: SuitePlan, records: list[RunRecord], out: Path) -> list[Path]:
    from iastar.bench import charts

    return charts.movingai_chart(records, out)


register(
    Suite(
        name="movingai",
        title="Moving AI benchmark maps",
        summary=(
            "every scenario in --dir: A* (no corner cutting) checked against the optimal "
            "lengths, IA* and Theta* compared with it"
        ),
        build=build,
        tabulate=tabulate,
        chart=_charts,
        chunk_size=40,
    )
)
