"""Options shared by the motion encodings."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import SpecError
from ..game.bits import ENCODINGS

#: The motion models: SEMANTICS.md section 2b (this paper) and 2a (Kress-Gazit et al. 2008).
MOTIONS: tuple[str, ...] = ("interleaved", "one-at-a-time")

#: The forms of the fairness assumption of interleaved motion.
FAIRNESS: tuple[str, ...] = ("per-robot", "per-region")


@dataclass(frozen=True, kw_only=True)
class EncodingOptions:
    """How a task becomes a game.

    Attributes
    ----------
    region_encoding
        ``"binary"`` (ceil(log2 |R|) bits and a range constraint, as slugs) or ``"onehot"``
        (one bit per region and an exactly-one constraint, as LTLMoP); used by
        :func:`mrsynth.encodings.encode_bits`.
    at_most_one_completion
        Interleaved motion only: the environment completes at most one motion per step (the
        paper's interleaving assumption).
    fairness
        Interleaved motion only: ``"per-robot"``, one goal ``[]<>(c_i' = a_i | a_i' != a_i)``
        per robot, or ``"per-region"``, the paper's ``[]<>(a_i = r -> c_i' = r)`` for every
        robot and region (same realizability, k*|R| goals instead of k).

    Raises
    ------
    SpecError
        On a value that is not one of the above.
    """

    region_encoding: str = "binary"
    at_most_one_completion: bool = True
    fairness: str = "per-robot"

    def __post_init__(self) -> None:
        if self.region_encoding not in ENCODINGS:
            raise SpecError(f"unknown region encoding {self.region_encoding!r}",
                            expected=" or ".join(ENCODINGS))
        if self.fairness not in FAIRNESS:
            raise SpecError(f"unknown fairness form {self.fairness!r}",
                            expected=" or ".join(FAIRNESS))
        if not isinstance(self.at_most_one_completion, bool):
            raise SpecError("at_most_one_completion must be true or false",
                            expected="a Boolean")
