"""Comparing variants query by query, the way the paper averages its changes.

The paper's "reduced by x % on average" is the mean over queries of the
per-query relative change (``iastar.bench.paper_data.mean_relative_change``);
the helpers here apply it to our records, only over queries on which both
variants found a path (a change against a failed search means nothing).
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Iterable, Sequence

from iastar.bench.paper_data import change_of_means, mean_relative_change
from iastar.bench.records import RunRecord

QueryKey = tuple[str, int, int]


def by_query(records: Iterable[RunRecord]) -> dict[QueryKey, dict[str, RunRecord]]:
    """Records grouped per query (suite, map, query), then by variant label, in key order."""
    grouped: dict[QueryKey, dict[str, RunRecord]] = defaultdict(dict)
    for record in sorted(records, key=lambda r: r.key):
        grouped[(record.suite, record.map_index, record.query_index)][record.variant] = record
    return dict(grouped)


def paired(
    records: Iterable[RunRecord], variant: str, baseline: str, measure: str
) -> list[tuple[float, float]]:
    """``(variant, baseline)`` values of ``measure`` on every query where both succeeded."""
    pairs: list[tuple[float, float]] = []
    for runs in by_query(records).values():
        a, b = runs.get(variant), runs.get(baseline)
        if a is None or b is None or not (a.success and b.success):
            continue
        pairs.append((a.measure(measure), b.measure(measure)))
    return pairs


def mean_change(
    records: Iterable[RunRecord], variant: str, baseline: str, measure: str
) -> float | None:
    """The paper's average change of ``variant`` against ``baseline`` (percent), or None."""
    return mean_relative_change(paired(records, variant, baseline, measure))


def mean_change_of_means(
    records: Iterable[RunRecord], variant: str, baseline: str, measure: str
) -> float | None:
    """The change of the means, for comparison with the paper's form."""
    return change_of_means(paired(records, variant, baseline, measure))


def mean(values: Sequence[float]) -> float | None:
    """Arithmetic mean of the finite values; None if there are none."""
    finite = [v for v in values if math.isfinite(v)]
    return statistics.fmean(finite) if finite else None


def median(values: Sequence[float]) -> float | None:
    """Median of the finite values; None if there are none."""
    finite = [v for v in values if math.isfinite(v)]
    return statistics.median(finite) if finite else None
