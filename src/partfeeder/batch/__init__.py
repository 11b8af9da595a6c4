"""Batch design over part catalogues, on one machine or on a Dask cluster.

``run_batch(catalogue, "push,fences,trap:gap", out)`` designs every device
for every part of a catalogue (a folder of part files or a manifest) and
writes one row per (part, device) to ``out`` (Parquet, CSV, every design's
JSON, a report); re-running on the same folder resumes.  Modules:

- :mod:`~partfeeder.batch.catalogue` reading folders and manifests;
- :mod:`~partfeeder.batch.options` device options (TOML/JSON file, ``--set``);
- :mod:`~partfeeder.batch.tasks` a (part, device) task and the worker that runs it;
- :mod:`~partfeeder.batch.executors` serial, local processes, Dask distributed;
- :mod:`~partfeeder.batch.results` rows, tables, the resume log;
- :mod:`~partfeeder.batch.report` ``report.md`` with figures;
- :mod:`~partfeeder.batch.run` :func:`run_batch`, the front door.

See ``docs/batch.md``.
"""

from __future__ import annotations

#: bump when rows computed by an older version must not be reused
RESULTS_VERSION = 1

from partfeeder.batch.run import BatchResult, run_batch  # noqa: E402

__all__ = ["RESULTS_VERSION", "BatchResult", "run_batch", "demo_section"]


def demo_section(out):  # type: ignore[no-untyped-def]
    """Demo section: the batch over the embedded example parts (see
    :func:`partfeeder.batch.demo.demo_section`)."""
    from partfeeder.batch.demo import demo_section as section

    return section(out)
