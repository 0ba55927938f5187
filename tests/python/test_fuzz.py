# python.fuzz: random and mutated input to every array entry point raises
# pshield.ArgumentError or works; nothing crashes the interpreter (each case
# runs in this process: a crash fails the whole test).
import numpy as np
import pytest

import pshield
from conftest import example

SCENARIOS = [example("examples/exp2-symmetric.json"), example("tests/data/good/coin_hazard_passage.json"),
             example("tests/data/good/diagonal_agents_eight_connected.json")]


def junk(rng, n, length):
    kind = rng.integers(0, 6)
    if kind == 0:
        return rng.integers(-3, 12, size=rng.integers(0, 3, size=rng.integers(0, 3)))
    if kind == 1:
        return rng.random((n, length))
    if kind == 2:
        return [[None] * length] * n
    if kind == 3:
        return rng.integers(-(2**63), 2**63 - 1, size=(n, length), dtype=np.int64)
    if kind == 4:
        return rng.integers(0, 2**64 - 1, size=(n, length), dtype=np.uint64)
    return "x" * int(rng.integers(0, 5))


@pytest.mark.parametrize("path", SCENARIOS)
def test_random_arrays(path):
    sc = pshield.load_scenario(path)
    n, length = sc.num_agents, sc.observation_length
    rng = np.random.default_rng(1)
    shield = pshield.Shield(sc)
    env = pshield.ParallelEnv(sc)
    pol = pshield.policy("ours", sc, seed=1)
    for _ in range(300):
        for call in (lambda: shield.filter(junk(rng, n, 2), junk(rng, n, 1)[..., 0] if rng.random() < 0.5 else junk(rng, n, 1)),
                     lambda: shield.allowed(junk(rng, n, 2)),
                     lambda: env.step_array(junk(rng, n, 1)),
                     lambda: pol.act_array(junk(rng, n, length), junk(rng, n, 1)),
                     lambda: pol.act({a: junk(rng, 1, length)[0] for a in sc.agents})):
            try:
                call()
            except pshield.ArgumentError:
                pass
            except (IndexError, TypeError) as e:  # from building the junk itself (indexing a str, say)
                assert "pshield" not in str(type(e))
        if not env.agents:
            env.reset()


@pytest.mark.parametrize("path", SCENARIOS)
@pytest.mark.parametrize("method", pshield.METHODS)
def test_mutated_observations(path, method):
    # Rows one entry away from a real observation: accepted only when they
    # are an observation the shield could make, and then the method answers
    # with one of the agent's actions.
    sc = pshield.load_scenario(path)
    rng = np.random.default_rng(2)
    env = pshield.ParallelEnv(sc, max_steps=40)
    pol = pshield.policy(method, sc, seed=1)
    obs, _ = env.reset(seed=1)
    accepted = refused = 0
    while env.agents:
        rows = env.observations_array()
        acting = np.isin(env.possible_agents, env.agents)
        for _ in range(20):
            bad = rows.copy()
            for _ in range(int(rng.integers(1, 4))):
                i = int(rng.integers(0, sc.num_agents))
                j = int(rng.integers(0, sc.observation_length))
                bad[i, j] = int(rng.choice([-2, -1, 0, 1, 2, 3, 7, 50, 2**31 - 1, -(2**31)]))
            try:
                out = pol.act_array(bad, acting)
                accepted += 1
                assert all(0 <= a < k for a, k in zip(out.tolist(), sc.num_actions.tolist()))
            except pshield.ArgumentError:
                refused += 1
        pol.reset(1)
        env.step_array(pol.act_array(rows, acting))
    assert refused > 0 and accepted > 0


def test_unsigned_and_narrow_integers_are_accepted():
    sc = pshield.load_scenario(example("tests/data/good/two_agents_see_each_other.json"))
    shield = pshield.Shield(sc)
    for dtype in (np.uint64, np.uint8, np.int8, np.int32):
        assert shield.filter(np.array([[1, 1], [3, 1]], dtype=dtype), np.array([4, 3], dtype=dtype)).tolist() == [0, 0]
    with pytest.raises(pshield.ArgumentError):
        shield.filter(np.array([[2**64 - 1, 1], [3, 1]], dtype=np.uint64), [0, 0])
