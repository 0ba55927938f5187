"""The built-in methods of ``pshield run`` as policies for pshield.ParallelEnv."""

from collections.abc import Mapping

from . import _numpy
from ._numpy import LazyNumpy, is_integer

np = LazyNumpy(globals())

from . import _pshield
from ._errors import ArgumentError
from .env import _check_scenario

METHODS = ("ours", "mis", "dynaq", "dmps", "iql", "greedy", "random")


class Policy:
    """A built-in method deciding for every agent, each from its own
    observation only (the CLI's controller, trained as ``pshield run`` trains
    it). Make one with :func:`pshield.policy`.

    - ``act(observations)``: {agent: observation row} (as ParallelEnv returns
      them) -> {agent: int action}. Call it once per step, for the agents
      acting: the controllers remember what each agent saw.
    - ``act_array(observations, acting)``: the same with an int array
      (num_agents, observation_length) and a bool array (num_agents,);
      returns an int64 array (num_agents,) (0 for agents not acting).
    - ``reset(seed)``: a new episode (call it with the env's reset seed).
    - ``run_episode(seed, trace=False)``: the CLI's simulator with this
      method, for comparison: run's figures, ``wall_s``, ``joint_steps`` and
      with ``trace=True`` the pshield-trace/1 as a dict.
    """

    def __init__(self, method, scenario, seed=1, k_stat=None, k_dyna=None, exact=False, protocol="priority",
                 no_protocol=False, r_shield="paper", pretrain="auto", with_obstacles=False, policy_file=None,
                 threads=1):
        _check_scenario(scenario)
        _numpy.require()
        if method not in METHODS:
            raise ArgumentError(f"method: {method!r} is not one of {', '.join(METHODS)}")
        for name, v in (("seed", seed), ("threads", threads)):
            if not is_integer(v) or v < 0 or v >= 2**64:
                raise ArgumentError(f"{name}: expected a non-negative integer, got {v!r}")
        for name, v, lo in (("k_stat", k_stat, 1), ("k_dyna", k_dyna, 0)):
            if v is not None and (not is_integer(v) or not lo <= v <= 64):
                raise ArgumentError(f"{name}: expected an integer in [{lo}, 64] or None, got {v!r}")
        for name, v in (("protocol", protocol), ("r_shield", r_shield), ("pretrain", pretrain)):
            if not isinstance(v, str):
                raise ArgumentError(f"{name}: expected a string, got {v!r}")
        if policy_file is not None:
            import os

            policy_file = os.fspath(policy_file)
        self.method = method
        self.scenario = scenario
        self._index = {a: i for i, a in enumerate(scenario.agents)}
        self._n = scenario.num_agents
        self._length = scenario.observation_length
        self._core = _pshield._PolicyCore(
            scenario, method, int(seed), 0 if k_stat is None else int(k_stat), -1 if k_dyna is None else int(k_dyna),
            bool(exact), not no_protocol, protocol, r_shield, pretrain, bool(with_obstacles), policy_file,
            int(threads))

    @property
    def shielded(self):
        """False for iql, which the CLI runs unshielded (in ParallelEnv it is shielded like everything)."""
        return self._core.shielded

    @property
    def pretrain_seconds(self):
        return self._core.pretrain_seconds

    def reset(self, seed):
        if not is_integer(seed) or seed < 0 or seed >= 2**64:
            raise ArgumentError(f"seed: expected an integer in [0, 2^64), got {seed!r}")
        self._core.reset(int(seed))

    def act(self, observations):
        if not isinstance(observations, Mapping):
            raise ArgumentError(f"observations: expected a dict {{agent: observation}}, got {type(observations).__name__}")
        full = np.full((self._n, self._length), -1, np.int64)
        acting = np.zeros(self._n, np.int64)
        names = list(observations)
        idx = []
        for name in names:
            i = self._index.get(name) if isinstance(name, str) else None
            if i is None:
                raise ArgumentError(f"observations: {name!r} is not an agent of this scenario")
            idx.append(i)
        if names:
            try:
                rows = np.stack([np.asarray(observations[a]) for a in names])
            except ValueError as e:
                raise ArgumentError(f"observations: rows of different shapes ({e})") from None
            if rows.shape != (len(names), self._length) or rows.dtype.kind not in "iu":
                raise ArgumentError(
                    f"observations: expected integer rows of length {self._length}, got shape {rows.shape[1:]} "
                    f"dtype {rows.dtype}")
            full[idx] = rows
            acting[idx] = 1
        out = self._core.act(full, acting).tolist()
        return {a: out[i] for a, i in zip(names, idx)}

    def act_array(self, observations, acting):
        acting = np.asarray(acting)
        if acting.dtype == bool:
            acting = acting.astype(np.int64)
        return self._core.act(observations, acting)

    def run_episode(self, seed=1, trace=False, threads=1):
        if not is_integer(seed) or seed < 0 or seed >= 2**64:
            raise ArgumentError(f"seed: expected an integer in [0, 2^64), got {seed!r}")
        if not is_integer(threads) or not 1 <= threads <= 256:
            raise ArgumentError(f"threads: expected an integer in [1, 256], got {threads!r}")
        return self._core.run_episode(int(seed), bool(trace), int(threads))

    def __repr__(self):
        return f"<pshield.Policy {self.method} for {self.scenario.name!r}>"


def policy(method, scenario, **kwargs):
    """``pshield.policy(method, scenario, seed=1, ...)``: one of METHODS as
    ``pshield run --method`` deploys it; the keyword arguments are run's
    options (k_stat, k_dyna, exact, protocol, no_protocol, r_shield, pretrain,
    with_obstacles, policy_file, threads)."""
    return Policy(method, scenario, **kwargs)
