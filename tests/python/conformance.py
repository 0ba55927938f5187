"""Our own PettingZoo ParallelEnv API checker (the contract of
pettingzoo.test.parallel_api_test, checked without pettingzoo): every key,
type and termination rule. Raises AssertionError naming the broken rule.
test_env.py shows it fails on mutant environments."""

import numpy as np


def _check_obs(env, observations, agents, what):
    assert isinstance(observations, dict), f"{what}: observations is not a dict"
    assert set(observations) == set(agents), f"{what}: observation keys {sorted(observations)} != {sorted(agents)}"
    for a, o in observations.items():
        assert isinstance(o, np.ndarray), f"{what}: observation of {a} is not an ndarray"
        assert env.observation_space(a).contains(o), f"{what}: observation of {a} is outside its space"


def check_parallel_env(env, seed=0, max_steps=10_000, act=None):
    """Runs one episode with sampled actions (or act(env, observations)) and
    checks the API. Returns the trace: a list of (actions, rewards) per step."""
    assert isinstance(env.possible_agents, list) and env.possible_agents, "possible_agents is not a non-empty list"
    assert len(set(env.possible_agents)) == len(env.possible_agents), "possible_agents has duplicates"
    assert env.unwrapped is env, "unwrapped is not the environment itself"
    env.reset(seed=seed, options={"options": 1})  # any options dict is accepted
    observations, infos = env.reset(seed=seed)
    assert isinstance(infos, dict), "reset: infos is not a dict"
    assert env.agents == env.possible_agents, "reset: agents != possible_agents"
    _check_obs(env, observations, env.agents, "reset")
    assert set(infos) == set(env.agents), "reset: info keys != agents"
    for a in env.possible_agents:
        space = env.action_space(a)
        assert hasattr(space, "sample") and hasattr(space, "contains"), f"action space of {a} lacks sample/contains"
        assert env.action_space(a) is space, f"action_space({a!r}) is a new object each call (seeding would not stick)"
        assert env.observation_space(a) is env.observation_space(a), f"observation_space({a!r}) is a new object"
    gone = set()
    trace = []
    steps = 0
    while env.agents:
        assert steps < max_steps, "the episode never ends"
        before = list(env.agents)
        assert not gone & set(before), "a finished agent came back"
        assert set(before) <= set(env.possible_agents), "agents holds names outside possible_agents"
        if act is None:
            actions = {a: env.action_space(a).sample() for a in before}
        else:
            actions = act(env, observations)
        for a, x in actions.items():
            assert env.action_space(a).contains(x), f"sampled action {x!r} of {a} is outside its space"
        result = env.step(actions)
        assert isinstance(result, tuple) and len(result) == 5, "step does not return a 5-tuple"
        observations, rewards, terminations, truncations, infos = result
        _check_obs(env, observations, before, "step")
        for name, d in (("rewards", rewards), ("terminations", terminations), ("truncations", truncations),
                        ("infos", infos)):
            assert isinstance(d, dict), f"step: {name} is not a dict"
            assert set(d) == set(before), f"step: {name} keys != the agents that acted"
        for a in before:
            assert isinstance(rewards[a], float), f"reward of {a} is not a float"
            assert isinstance(terminations[a], bool), f"termination of {a} is not a bool"
            assert isinstance(truncations[a], bool), f"truncation of {a} is not a bool"
            info = infos[a]
            assert isinstance(info, dict), f"info of {a} is not a dict"
            assert isinstance(info.get("collisions"), int), f"info of {a} lacks an int 'collisions'"
            assert isinstance(info.get("intervened"), bool), f"info of {a} lacks a bool 'intervened'"
            assert isinstance(info.get("done"), bool), f"info of {a} lacks a bool 'done'"
            assert info["done"] == terminations[a], f"info['done'] of {a} differs from its termination"
        expected = [a for a in before if not (terminations[a] or truncations[a])]
        assert env.agents == expected, f"agents after the step {env.agents[:5]} != {expected[:5]} (order kept, finished dropped)"
        gone |= {a for a in before if terminations[a] or truncations[a]}
        trace.append((dict(actions), dict(rewards)))
        steps += 1
    return trace
