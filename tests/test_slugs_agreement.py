"""Random structuredslugs specifications: every back end gives one answer, and slugs' answer.

The generator is ``experiments/slugs_agreement.py``'s (Boolean and integer variables, every
section, primes, comparisons and sums); slugs decides through its own translator when ``SLUGS``
names its binary.
"""

from __future__ import annotations

import os
import random
import re

import pytest

import mrsynth
from test_experiments import _script

SOLVERS = ("explicit", "bdd", "pysat", "z3")


@pytest.fixture(scope="module")
def agreement():
    return _script("slugs_agreement")


def test_the_generator_uses_what_slugs_files_hold(agreement):
    texts = [agreement.random_spec(random.Random(seed)) for seed in range(60)]
    joined = "\n".join(texts)
    for section in ("ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS", "ENV_LIVENESS",
                    "SYS_LIVENESS"):
        assert f"[{section}]" in joined, section
    assert re.search(r": [1-9]\.\.\.", joined), "an integer whose range starts above 0"
    assert re.search(r": 0\.\.\.(3|5|6)\b", joined), "a range that is not a power of two"
    assert " + " in joined and "<=" in joined and "<->" in joined and "'" in joined


@pytest.mark.parametrize("seed", range(16))
def test_every_back_end_gives_the_same_answer(agreement, seed, tmp_path):
    rng = random.Random(1000 + seed)
    path = tmp_path / "spec.structuredslugs"
    path.write_text(agreement.random_spec(rng))
    robotics = seed % 3 == 0
    answers = {s: mrsynth.synthesize(str(path), s, strategy=False,
                                     robotics_semantics=robotics or None).realizable
               for s in SOLVERS}
    assert len(set(answers.values())) == 1, (answers, path.read_text())
    # and the answer comes with a controller that the verifier accepts
    result = mrsynth.synthesize(str(path), "bdd", robotics_semantics=robotics or None)
    assert result.realizable == answers["bdd"]
    assert result.report is not None and result.report.ok, result.report


SLUGS = os.environ.get("SLUGS")


@pytest.mark.skipif(not SLUGS, reason="SLUGS does not name slugs' binary")
@pytest.mark.parametrize("seed", range(20))
def test_slugs_gives_the_same_answer(agreement, seed, tmp_path):
    rng = random.Random(2000 + seed)
    path = tmp_path / "spec.structuredslugs"
    path.write_text(agreement.random_spec(rng))
    robotics = seed % 3 == 1
    expected = agreement.slugs_answer(path, SLUGS, 60.0, robotics)
    assert isinstance(expected, bool), expected
    assert agreement.mrsynth_answer(path, "bdd", robotics) == expected
    # mrsynth reads the translator's slugsin file to the same answer
    assert agreement.mrsynth_answer(path.with_suffix(".slugsin"), "bdd", robotics) == expected
