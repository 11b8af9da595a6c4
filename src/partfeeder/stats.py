"""Statistics of repeated runs, shared by the physics engines and the validation
reports: the Wilson interval and the summary of physics runs."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from partfeeder.errors import InvalidInput

__all__ = ["wilson_interval", "PhysicsResult"]


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion.

    Unlike the normal approximation it stays inside ``[0, 1]`` and is useful
    at 0 or ``n`` successes, which is exactly where good designs sit.

    Examples
    --------
    >>> lo, hi = wilson_interval(200, 200)
    >>> round(lo, 4), hi
    (0.9812, 1.0)
    >>> wilson_interval(0, 0)
    (0.0, 1.0)
    """
    if n <= 0:
        return 0.0, 1.0
    if not 0 < confidence < 1:
        raise InvalidInput("confidence must be in (0, 1)")
    from statistics import NormalDist

    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = successes / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


@dataclass(frozen=True)
class PhysicsResult:
    """Summary of physics runs of one design.

    Attributes
    ----------
    engine : str
        ``"pymunk"`` or ``"mujoco"`` with its version.
    model : str
        What is simulated, in one sentence.
    success : tuple of bool
        Per run: left the feeder in the predicted orientation.
    finals : tuple of float or None
        Per run, the final orientation (planar contact direction, radians) or
        ``None`` when the part did not leave the feeder (stuck, fell off).
    notes : tuple of str
        Findings: where physics and model disagree and why.
    extra : dict
        Engine-specific measurements (tip misalignment, fitted effective
        friction, resting faces, ...).
    """

    engine: str
    model: str
    success: tuple[bool, ...]
    finals: tuple[float | None, ...]
    notes: tuple[str, ...] = ()
    extra: dict[str, Any] = field(default_factory=dict)
    confidence: float = 0.95

    @property
    def trials(self) -> int:
        return len(self.success)

    @property
    def successes(self) -> int:
        return int(sum(self.success))

    @property
    def success_rate(self) -> float:
        return self.successes / self.trials if self.trials else float("nan")

    @property
    def interval(self) -> tuple[float, float]:
        return wilson_interval(self.successes, self.trials, self.confidence)

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.interval
        return {
            "kind": "physics",
            "engine": self.engine,
            "model": self.model,
            "trials": self.trials,
            "successes": self.successes,
            "success_rate": self.success_rate,
            "confidence": self.confidence,
            "interval": [lo, hi],
            "final_orientations": list(self.finals),
            "run_success": list(self.success),
            "notes": list(self.notes),
            **self.extra,
        }
