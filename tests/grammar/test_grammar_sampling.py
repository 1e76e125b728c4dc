"""Random sampling: 1000 seeded samples are valid, round-trip through JSON and hash
the same in a fresh interpreter."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from collections import Counter

import numpy as np
import pytest

from core.errors import InputError
from core.grammar import Design, default_grammar, derive, sample_design

N_SAMPLES = 1000


def test_samples_are_complete_and_valid(samples):
    g = default_grammar()
    assert len(samples) == N_SAMPLES
    for d in samples:
        d.finalize()
        topo = d.topology()
        assert topo.segments[0].kind == "nose" and topo.segments[-1].kind == "tail"
        assert g.limit("hull").min <= topo.n_hulls <= g.limit("hull").max
        assert 1 <= len(topo.batteries) <= g.limit("battery").max
        assert sum(t.main for t in topo.thrusters) == 1
        assert sum(not t.main for t in topo.thrusters) <= g.limit("thruster_mount").max
        # the recorded derivation regrows exactly this graph
        assert derive(d.steps).graph == d.graph
        assert d.theta is not None and set(d.theta) == {p for p, _ in d.theta_items}


def test_json_round_trip_is_identical(samples):
    for d in samples:
        blob = json.dumps(d.to_json(), sort_keys=True)
        back = Design.from_json(json.loads(blob))
        assert back == d
        assert back.theta == d.theta and back.steps == d.steps
        assert json.dumps(back.to_json(), sort_keys=True) == blob


def test_same_seed_same_design_and_seeds_differ(samples):
    for seed in (0, 7, 999):
        assert sample_design(seed) == samples[seed]
    assert sample_design(np.random.default_rng(5)) == samples[5]
    assert len({d.steps for d in samples[:50]}) > 40


def test_at_least_50_distinct_topologies(samples):
    hashes = Counter(d.topology_hash() for d in samples)
    assert len(hashes) >= 50
    # every hull count and both main thruster models occur
    assert {d.topology().n_hulls for d in samples} == set(range(1, default_grammar().limit("hull").max + 1))
    assert {t.model for d in samples for t in d.topology().thrusters if t.main} == {"t200", "t500"}
    assert any(t.mirrored for d in samples for t in d.topology().thrusters)


_CHILD = """
import json, sys
from core.grammar import sample_design
print(json.dumps([sample_design(s).topology_hash() for s in range(int(sys.argv[1]))]))
"""


def test_hashes_are_the_same_in_a_fresh_interpreter(samples):
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, str(N_SAMPLES)],
        capture_output=True, text=True, check=True, timeout=120,
        env={**os.environ, "PYTHONHASHSEED": "12345"},
    )
    assert json.loads(out.stdout) == [d.topology_hash() for d in samples]


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True, None])
def test_bad_seed(seed):
    with pytest.raises(InputError, match="seed"):
        sample_design(seed)
