# python.env: the ParallelEnv contract (our checker and, when installed,
# PettingZoo's), its mutants, determinism, the shield in the loop, and the
# built-in methods reproducing the CLI's episodes.
import json
import subprocess

import numpy as np
import pytest

import pshield
from conformance import check_parallel_env
from conftest import example

CORRIDOR = example("examples/exp1-narrow-corridor.json")
SYMMETRIC = example("examples/exp2-symmetric.json")
VANISH = example("examples/exp3-crowded-passage-vanish.json")
SEE = example("tests/data/good/two_agents_see_each_other.json")
BLIND = example("tests/data/good/blind_agents_two_apart_collide.json")
EIGHT = example("tests/data/good/diagonal_agents_eight_connected.json")
COINS = example("tests/data/good/coin_hazard_passage.json")


@pytest.mark.parametrize("path", [CORRIDOR, SYMMETRIC, VANISH, SEE, EIGHT, COINS])
def test_conformance(path):
    env = pshield.ParallelEnv(pshield.load_scenario(path), max_steps=60)
    check_parallel_env(env, seed=3)


def test_pettingzoo_api_test():
    pettingzoo_test = pytest.importorskip("pettingzoo.test")  # not a Debian 12 package
    env = pshield.ParallelEnv(pshield.load_scenario(CORRIDOR), max_steps=50, spaces="gymnasium")
    pettingzoo_test.parallel_api_test(env, num_cycles=100)


# Mutants: environments that break one rule each; the checker must catch every one.
class KeepsFinished(pshield.ParallelEnv):
    def step(self, actions):
        before = list(self.agents)
        out = super().step(actions)
        if self.agents:
            self.agents = before  # never drops a finished agent
        return out


class DropsAReward(pshield.ParallelEnv):
    def step(self, actions):
        o, r, te, tr, i = super().step(actions)
        r.pop(next(iter(r)))
        return o, r, te, tr, i


class FloatObservations(pshield.ParallelEnv):
    def step(self, actions):
        o, r, te, tr, i = super().step(actions)
        return {a: v.astype(float) for a, v in o.items()}, r, te, tr, i


class NoInterventionInfo(pshield.ParallelEnv):
    def step(self, actions):
        o, r, te, tr, i = super().step(actions)
        for v in i.values():
            del v["intervened"]
        return o, r, te, tr, i


class IntTerminations(pshield.ParallelEnv):
    def step(self, actions):
        o, r, te, tr, i = super().step(actions)
        return o, r, {a: int(v) for a, v in te.items()}, tr, i


class FreshSpaces(pshield.ParallelEnv):
    def action_space(self, agent):
        return pshield.Discrete(self.scenario.num_actions[self.possible_agents.index(agent)])


class RefusesOptions(pshield.ParallelEnv):
    def reset(self, seed=None, options=None):
        if options:
            raise ValueError("no options")
        return super().reset(seed=seed)


class ReordersAgents(pshield.ParallelEnv):
    def step(self, actions):
        out = super().step(actions)
        self.agents = list(reversed(self.agents))
        return out


@pytest.mark.parametrize("mutant", [KeepsFinished, DropsAReward, FloatObservations, NoInterventionInfo,
                                    IntTerminations, ReordersAgents, FreshSpaces, RefusesOptions])
def test_checker_catches_mutants(mutant):
    env = mutant(pshield.load_scenario(CORRIDOR), max_steps=200)
    with pytest.raises((AssertionError, ValueError)) as e:
        ours = pshield.policy("ours", env.scenario, seed=1)
        check_parallel_env(env, seed=1, act=lambda e, obs: ours.act({a: obs[a] for a in e.agents}))
    assert e.type is AssertionError or mutant is RefusesOptions


def test_agents_shrink_and_step_after_the_end_fails():
    sc = pshield.load_scenario(CORRIDOR)
    env = pshield.ParallelEnv(sc)
    pol = pshield.policy("ours", sc, seed=1)
    obs, _ = env.reset(seed=1)
    sizes = [len(env.agents)]
    while env.agents:
        obs, rew, term, trunc, infos = env.step(pol.act(obs))
        obs = {a: obs[a] for a in env.agents}
        sizes.append(len(env.agents))
    assert sizes[0] == 2 and sizes[-1] == 0 and sorted(sizes, reverse=True) == sizes
    assert not any(trunc.values())
    with pytest.raises(pshield.ArgumentError):
        env.step({})


def test_truncation_at_max_steps():
    env = pshield.ParallelEnv(pshield.load_scenario(CORRIDOR), max_steps=3)
    env.reset(seed=0)
    for _ in range(3):
        _, _, term, trunc, _ = env.step({a: 0 for a in env.agents})
    assert all(trunc.values()) and not any(term.values()) and env.agents == [] and env.t == 3


def trace(env, seed, steps=40):
    env.reset(seed=seed)
    out = []
    for _ in range(steps):
        if not env.agents:
            break
        actions = {a: env.action_space(a).sample() for a in env.agents}
        _, rewards, _, _, infos = env.step(actions)
        out.append((actions, rewards, {a: i["action"] for a, i in infos.items()}, env.state().tolist()))
    return out


def test_same_seed_same_trace():
    sc = pshield.load_scenario(SYMMETRIC)
    a = trace(pshield.ParallelEnv(sc), 7)
    b = trace(pshield.ParallelEnv(sc), 7)
    assert a == b
    assert a != trace(pshield.ParallelEnv(sc), 8)
    # spaces draw from rng.hpp: the same seed, the same samples
    s1, s2 = pshield.Discrete(5, seed=4), pshield.Discrete(5, seed=4)
    assert [s1.sample() for _ in range(20)] == [s2.sample() for _ in range(20)]
    r = pshield.Rng(4)
    assert s1.seed(4) == [4] and s1.sample() == r.below(5)


def test_random_actions_never_collide_under_a_certified_shield():
    sc = pshield.load_scenario(SYMMETRIC)
    assert pshield.certify(sc, performance_episodes=0)["verdict"] == "certified"
    env = pshield.ParallelEnv(sc, max_steps=300)
    collisions = interventions = 0
    for seed in range(5):
        env.reset(seed=seed)
        while env.agents:
            _, _, _, _, infos = env.step({a: env.action_space(a).sample() for a in env.agents})
            collisions += sum(i["collisions"] for i in infos.values())
            interventions += sum(i["intervened"] for i in infos.values())
    assert collisions == 0
    assert interventions > 0  # the shield did step in: the property was exercised


def test_collisions_are_reported_where_the_shield_cannot_see():
    # Sensing range 1, two cells apart: both shields allow the move into the
    # middle (certify says violated), the env applies it and reports it.
    env = pshield.ParallelEnv(pshield.load_scenario(BLIND))
    env.reset(seed=0)
    _, rewards, _, _, infos = env.step({"a": 4, "b": 3})
    assert infos["a"]["collisions"] == 1 and infos["b"]["collisions"] == 1
    assert not infos["a"]["intervened"]
    assert env.state().tolist() == [[1, 1], [3, 1]]  # both stayed put (T's conflict rule)
    assert rewards["a"] < -1


def test_an_action_that_would_collide_is_filtered():
    env = pshield.ParallelEnv(pshield.load_scenario(SEE))
    env.reset(seed=0)
    env.step({"a": 4, "b": 3})  # a right to (2, 1), b left to (4, 3)
    env.step({"a": 0, "b": 1})  # b up to (4, 2)? a wall: stays
    obs = env.observations_array()
    pos = env.state()
    shield = pshield.Shield(env.scenario)
    # any proposal the env applies equals what Shield.filter gives
    for a_act in range(5):
        for b_act in range(5):
            expect = shield.filter(pos, [a_act, b_act]).tolist()
            e2 = pshield.ParallelEnv(env.scenario)
            e2.reset()
            e2.step({"a": 4, "b": 3})
            e2.step({"a": 0, "b": 1})
            _, _, _, _, infos = e2.step({"a": a_act, "b": b_act})
            assert [infos["a"]["action"], infos["b"]["action"]] == expect
            assert [infos["a"]["intervened"], infos["b"]["intervened"]] == [expect[0] != a_act, expect[1] != b_act]
    assert obs.shape == (2, env.scenario.observation_length)


def test_bad_actions_raise():
    env = pshield.ParallelEnv(pshield.load_scenario(CORRIDOR))
    env.reset()
    for bad in ({"red": 0}, {"red": 0, "green": 0, "blue": 0}, {"red": 9, "green": 0}, {"red": -1, "green": 0},
                {"red": 5, "green": 0}, {"red": 1.0, "green": 0}, {"red": "up", "green": 0},
                {"red": True, "green": 0}, {"red": None, "green": 0}, {3: 0, "green": 0}, [0, 0], None,
                {"red": np.True_, "green": 0}, {"red": 2**70, "green": 0}, {"red": np.uint64(2**63), "green": 0},
                {"red": np.array([1]), "green": 0}, {"red": [1], "green": 0}, {"red": np.int8(9), "green": 0}):
        with pytest.raises(pshield.ArgumentError):
            env.step(bad)
    assert env.t == 0  # nothing was applied
    with pytest.raises(pshield.ArgumentError):
        env.step_array(np.array([0, 9]))
    with pytest.raises(pshield.ArgumentError):
        env.step_array(np.array([0, 0, 0]))
    with pytest.raises(pshield.ArgumentError):
        env.action_space("blue")
    with pytest.raises(pshield.ArgumentError):
        env.observation_space(0)
    for kwargs in ({"seed": -1}, {"seed": 1.5}, {"seed": "1"}, {"options": 3}, {"options": [1]}):
        with pytest.raises(pshield.ArgumentError):
            env.reset(**kwargs)
    for kwargs in ({"max_steps": 0}, {"max_steps": "10"}, {"spaces": "gym"}):
        with pytest.raises(pshield.ArgumentError):
            pshield.ParallelEnv(env.scenario, **kwargs)
    with pytest.raises(pshield.ArgumentError):
        pshield.ParallelEnv(CORRIDOR)


def test_finished_agent_cannot_act():
    sc = pshield.load_scenario(CORRIDOR)
    env = pshield.ParallelEnv(sc)
    pol = pshield.policy("ours", sc, seed=1)
    obs, _ = env.reset(seed=1)
    while len(env.agents) == 2:
        obs, *_ = env.step(pol.act(obs))
        obs = {a: obs[a] for a in env.agents}
    gone = next(a for a in env.possible_agents if a not in env.agents)
    with pytest.raises(pshield.ArgumentError):
        env.step({gone: 0, env.agents[0]: 0})


def positions_of(env, pol, seed):
    obs, _ = env.reset(seed=seed)
    pol.reset(seed)
    seen = [env.state().tolist()]
    while env.agents:
        obs, *_ = env.step(pol.act(obs))
        obs = {a: obs[a] for a in env.agents}
        seen.append(env.state().tolist())
    return seen


def trace_positions(tr):
    return [s["positions"] for s in tr["steps"]] + [tr["final_positions"]]


@pytest.mark.parametrize("method", pshield.METHODS)
def test_env_reproduces_run_episode(method):
    sc = pshield.load_scenario(CORRIDOR)
    pol = pshield.policy(method, sc, seed=2)
    ref = pol.run_episode(seed=5, trace=True)
    got = positions_of(pshield.ParallelEnv(sc), pol, 5)
    if not pol.shielded:  # iql: the CLI runs it unshielded, the env never does
        return
    assert got == trace_positions(ref["trace"])


@pytest.mark.parametrize("path, seed", [(CORRIDOR, 1), (SYMMETRIC, 4)])  # the first is docs/python.md's claim
def test_env_reproduces_the_cli_run(cli, tmp_path, path, seed):
    out = tmp_path / "t.json"
    subprocess.run([cli, "run", path, "--episodes", "1", "--seed", str(seed), "--trace", str(out), "--quiet"],
                   check=True)
    sc = pshield.load_scenario(path)
    got = positions_of(pshield.ParallelEnv(sc), pshield.policy("ours", sc, seed=seed), seed)
    expected = trace_positions(json.loads(out.read_text()))
    assert len(expected) > 2 and got == expected


def test_policy_rejects_bad_input():
    sc = pshield.load_scenario(CORRIDOR)
    for args, kwargs in ((("fastest", sc), {}), (("ours", CORRIDOR), {}), (("ours", sc), {"seed": -1}),
                         (("ours", sc), {"k_stat": 0}), (("ours", sc), {"k_stat": 65}), (("ours", sc), {"k_dyna": "2"}),
                         (("ours", sc), {"protocol": "fair"}), (("ours", sc), {"pretrain": "none"}),
                         (("ours", sc), {"threads": 0})):
        with pytest.raises(pshield.ArgumentError):
            pshield.policy(*args, **kwargs)
    with pytest.raises(pshield.PolicyError) as e:
        pshield.policy("ours", sc, policy_file=CORRIDOR)
    assert e.value.id.startswith("pshield.policy.")
    pol = pshield.policy("greedy", sc)
    for kwargs in ({"seed": "1"}, {"seed": -2}, {"threads": 0}, {"threads": "2"}):
        with pytest.raises(pshield.ArgumentError):
            pol.run_episode(**kwargs)
    with pytest.raises(pshield.ArgumentError):
        pol.reset(None)
    env = pshield.ParallelEnv(sc)
    obs, _ = env.reset()
    for bad in ({"blue": obs["red"]}, {"red": obs["red"][:3]}, {"red": obs["red"].astype(float)}, [obs["red"]],
                {"red": "x"}):
        with pytest.raises(pshield.ArgumentError):
            pol.act(bad)
    forged = dict(obs)
    forged["red"] = obs["red"].copy()
    forged["red"][0] = 0  # a wall
    with pytest.raises(pshield.ArgumentError):
        pol.act(forged)
    forged["red"] = obs["red"].copy()
    forged["red"][5] = 99  # more neighbours than slots
    with pytest.raises(pshield.ArgumentError):
        pol.act(forged)
    # neighbours the shield could not have observed
    for slot in ([1, 7, 7, 0],   # green, but out of range
                 [0, 1, 1, 0],   # itself
                 [1, 1, 1, 0],   # on its own cell
                 [7, 2, 1, 0],   # no such agent
                 [1, 2, 1, 2]):  # parked is 0 or 1
        forged["red"] = obs["red"].copy()
        forged["red"][5] = 1
        forged["red"][6:10] = slot
        with pytest.raises(pshield.ArgumentError):
            pol.act(forged)


def test_array_fast_path_matches_dicts():
    sc = pshield.load_scenario(SYMMETRIC)
    a, b = pshield.ParallelEnv(sc), pshield.ParallelEnv(sc)
    pa, pb = pshield.policy("ours", sc, seed=1), pshield.policy("ours", sc, seed=1)
    obs, _ = a.reset(seed=1)
    b.reset(seed=1)
    while a.agents:
        obs, *_ = a.step(pa.act(obs))
        obs = {x: obs[x] for x in a.agents}
        acting = np.isin(b.possible_agents, b.agents)
        b.step_array(pb.act_array(b.observations_array(), acting))
        assert a.state().tolist() == b.state().tolist()
    assert b.agents == []


def test_env_filters_a_head_on_move():
    # a walks right along the top row, b comes up the right column: two
    # apart on the row, both step into (4, 1). The shield stops both.
    env = pshield.ParallelEnv(pshield.load_scenario(SEE))
    env.reset(seed=0)
    for actions in ({"a": 4, "b": 1}, {"a": 4, "b": 0}, {"a": 0, "b": 1}):
        env.step(actions)
    assert env.state().tolist() == [[3, 1], [5, 1]]
    _, _, _, _, infos = env.step({"a": 4, "b": 3})
    assert infos["a"]["intervened"] and infos["b"]["intervened"]
    assert infos["a"]["action"] == 0 and infos["b"]["action"] == 0
    assert infos["a"]["collisions"] == 0
    assert env.state().tolist() == [[3, 1], [5, 1]]
    # moving apart is applied as proposed
    _, _, _, _, infos = env.step({"a": 3, "b": 0})
    assert not infos["a"]["intervened"] and env.state().tolist() == [[2, 1], [5, 1]]
