"""pshield.ParallelEnv: a scenario as a PettingZoo-style parallel environment.

Every action goes through the deployed shield: the environment hands the
proposals to runtime's shielded_step, the code path of the CLI's simulator
(run_episode), which filters each active agent's proposal with the verified
shield phi_i on the agent's own observation and then applies the step
function T. Nothing here can move an agent otherwise.
"""

from collections.abc import Mapping

from . import _numpy
from ._numpy import LazyNumpy, is_integer

np = LazyNumpy(globals())

from . import _pshield
from ._errors import ArgumentError
from . import spaces as _spaces

# The observation row of one agent (int32, length Scenario.observation_length):
#   [0] x, [1] y              its cell
#   [2] goal_x, [3] goal_y    its goal, -1 -1 for a coin-collecting agent
#   [4] done                  1 once its task is finished (or it vanished)
#   [5] k                     how many neighbours it senses now
#   then neighbour_slots slots of 4: (agent index, x, y, parked), the first k
#   filled in the shield's order, the rest -1
#   then one entry per coin: 1 while the agent believes it present
HEADER = 6
SLOT = 4


def _check_scenario(scenario):
    if not isinstance(scenario, _pshield.Scenario):
        raise ArgumentError(f"scenario: expected a pshield.Scenario (pshield.load_scenario), got {type(scenario).__name__}")
    return scenario


def _as_action(name, a):
    if isinstance(a, (bool, np.bool_)):
        raise ArgumentError(f"actions[{name!r}]: expected an integer action, got a bool")
    if is_integer(a):
        return int(a)
    if isinstance(a, np.ndarray) and a.shape == () and a.dtype.kind in "iu":
        return int(a)
    raise ArgumentError(f"actions[{name!r}]: expected an integer action, got {type(a).__name__}")


class ParallelEnv:
    """The PettingZoo ParallelEnv API over a pshield scenario.

    ``ParallelEnv(scenario, max_steps=None, spaces="pshield")``

    - ``possible_agents``: the agents' names, in scenario order; ``agents``:
      those still acting (an agent leaves once its task is done or the
      episode is truncated at ``max_steps``, the scenario's by default).
    - ``reset(seed=None, options=None)`` -> ``(observations, infos)`` (no
      options are defined; a dict is accepted and ignored).
    - ``step(actions)`` with ``actions`` a dict {agent name: int action} for
      exactly the agents in ``agents`` -> ``(observations, rewards,
      terminations, truncations, infos)``, dicts keyed by the agents that were
      acting. ``infos[a]`` holds ``collisions`` (conflicts the agent was in
      this step: 0 under a certified shield), ``intervened`` (the shield
      replaced its proposal by stay), ``done`` and ``action`` (what was applied).
    - ``observation_space(a)``: Box(-1, high, (observation_length,), int32);
      ``action_space(a)``: Discrete(5) or Discrete(9) (0 stay, 1 up, 2 down,
      3 left, 4 right, 5 up_left, 6 up_right, 7 down_left, 8 down_right).
      ``spaces="gymnasium"`` returns gymnasium's spaces (when installed).
    - ``step_array(actions)``: the same step with an int array (num_agents,)
      (entries of agents not acting are ignored), returning arrays; the fast
      path, one crossing into C++ per step.
    """

    metadata = {"name": "pshield_parallel_v0", "render_modes": [], "is_parallelizable": True}
    render_mode = None

    def __init__(self, scenario, max_steps=None, spaces="pshield"):
        self.scenario = _check_scenario(scenario)
        _numpy.require()
        if max_steps is None:
            max_steps = scenario.max_steps
        if not is_integer(max_steps) or max_steps < 1:
            raise ArgumentError(f"max_steps: expected a positive integer, got {max_steps!r}")
        if spaces not in ("pshield", "gymnasium"):
            raise ArgumentError(f"spaces: expected 'pshield' or 'gymnasium', got {spaces!r}")
        self.max_steps = int(max_steps)
        self._core = _pshield._EnvCore(scenario)
        self.possible_agents = list(scenario.agents)
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.num_agents_total = len(self.possible_agents)
        n = self.num_agents_total
        length = scenario.observation_length
        high = max(scenario.width - 1, scenario.height - 1, n - 1, scenario.neighbour_slots, 1)
        counts = scenario.num_actions.tolist()
        if spaces == "gymnasium":
            try:
                import gymnasium
            except ImportError as e:
                raise ArgumentError("spaces='gymnasium' needs gymnasium installed") from e
            self._action_spaces = [gymnasium.spaces.Discrete(k) for k in counts]
            self._observation_spaces = [
                gymnasium.spaces.Box(-1, high, (length,), np.int32) for _ in range(n)
            ]
        else:
            self._action_spaces = [_spaces.Discrete(k) for k in counts]
            self._observation_spaces = [_spaces.Box(-1, high, (length,), np.int32) for _ in range(n)]
        self._set_live(list(range(n)))

    # -- the API ---------------------------------------------------------
    def observation_space(self, agent):
        return self._observation_spaces[self._agent_index(agent)]

    def action_space(self, agent):
        return self._action_spaces[self._agent_index(agent)]

    @property
    def unwrapped(self):
        return self

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    def reset(self, seed=None, options=None):
        # No options are defined; a dict of others is accepted and ignored, as
        # PettingZoo's API test passes one.
        if options is not None and not isinstance(options, Mapping):
            raise ArgumentError(f"options: expected a dict or None, got {type(options).__name__}")
        if seed is not None:
            seed = _spaces._check_seed(seed)
            for i in range(self.num_agents_total):
                self._action_spaces[i].seed(_pshield.stream_seed(seed, 2 * i))
                self._observation_spaces[i].seed(_pshield.stream_seed(seed, 2 * i + 1))
        self._core.reset()
        live = self._core.active()
        on_grid = self._core.on_grid()
        self._set_live(list(range(self.num_agents_total)))
        obs = self._core.observations()
        done = (~live | ~on_grid).tolist()
        observations = {a: obs[i] for i, a in enumerate(self.possible_agents)}
        infos = {
            a: {"collisions": 0, "intervened": False, "done": done[i], "action": 0}
            for i, a in enumerate(self.possible_agents)
        }
        return observations, infos

    def step(self, actions):
        if not isinstance(actions, Mapping):
            raise ArgumentError(f"actions: expected a dict {{agent: action}}, got {type(actions).__name__}")
        if not self.agents:
            raise ArgumentError("step(): every agent has finished or the episode was truncated; call reset()")
        arr = self._actions_array(actions)
        if len(actions) != len(self.agents):
            missing = [a for a in self.agents if a not in actions]
            raise ArgumentError(f"actions: no action for {missing[:5]}{' ...' if len(missing) > 5 else ''}")
        acting = self.agents
        idx = self._live_idx
        r = self._step_arrays(arr)
        obs = r["observations"]
        rew = r["rewards"].tolist()
        term = r["terminations"].tolist()
        trunc = r["truncations"].tolist()
        col = r["collisions"].tolist()
        iv = r["intervened"].tolist()
        app = r["actions"].tolist()
        observations = {a: obs[i] for a, i in zip(acting, idx)}
        rewards = {a: rew[i] for a, i in zip(acting, idx)}
        terminations = {a: term[i] for a, i in zip(acting, idx)}
        truncations = {a: trunc[i] for a, i in zip(acting, idx)}
        infos = {
            a: {"collisions": col[i], "intervened": iv[i], "done": term[i], "action": app[i]}
            for a, i in zip(acting, idx)
        }
        return observations, rewards, terminations, truncations, infos

    def step_array(self, actions):
        """One step with an int array (num_agents,) of proposals. Returns a
        dict of arrays over every agent: observations (num_agents,
        observation_length) int32, rewards float64, terminations, truncations,
        intervened, acting (bool), collisions and actions (applied) int64."""
        if not self.agents:
            raise ArgumentError("step_array(): every agent has finished or the episode was truncated; call reset()")
        return self._step_arrays(actions)

    def observations_array(self):
        """The current observations, (num_agents, observation_length) int32."""
        return self._core.observations()

    def close(self):
        pass

    def render(self):
        return None

    def state(self):
        """The joint state: positions (num_agents, 2) of (x, y)."""
        return self._core.positions()

    @property
    def t(self):
        """Joint steps taken since reset."""
        return self._core.t

    # -- internals -------------------------------------------------------
    def _actions_array(self, actions):
        # The dict converted once: names to indices, values to one int array
        # (checked in C++ against each agent's actions); the per-entry loop
        # below runs only to name what is wrong.
        index = self._index
        values = list(actions.values())
        try:
            idx = [index[name] for name in actions]
            vals = np.asarray(values)
            ok = (vals.dtype.kind in "iu" and vals.shape == (len(idx),)
                  and not any(isinstance(v, (bool, np.bool_)) for v in values)
                  and bool(self._live_mask[idx].all()))
        except (KeyError, TypeError, ValueError, OverflowError):
            ok = False
        arr = np.zeros(self.num_agents_total, np.int64)
        if ok:
            arr[idx] = vals
            return arr
        live = self._live_mask
        for name, a in actions.items():
            i = self._index.get(name) if isinstance(name, str) else None
            if i is None:
                raise ArgumentError(f"actions: {name!r} is not an agent of this scenario")
            if not live[i]:
                raise ArgumentError(f"actions: agent {name!r} is no longer acting (it finished or was truncated)")
            try:
                arr[i] = _as_action(name, a)
            except OverflowError:
                raise ArgumentError(f"actions[{name!r}]: {a!r} is out of range") from None
        return arr

    def _agent_index(self, agent):
        i = self._index.get(agent) if isinstance(agent, str) else None
        if i is None:
            raise ArgumentError(f"{agent!r} is not an agent of this scenario")
        return i

    def _set_live(self, idx):
        self._live_idx = idx
        self.agents = [self.possible_agents[i] for i in idx]
        mask = np.zeros(self.num_agents_total, bool)
        mask[idx] = True
        self._live_mask = mask

    def _step_arrays(self, actions):
        applied, rewards, collisions, intervened, done, acting = self._core.step(actions)
        obs = self._core.observations()
        truncated = self._core.t >= self.max_steps
        trunc = acting & ~done if truncated else np.zeros_like(done)
        if truncated:
            self._set_live([])
        else:
            self._set_live(np.flatnonzero(self._live_mask & ~done).tolist())
        return {
            "observations": obs,
            "rewards": rewards,
            "terminations": done & acting,
            "truncations": trunc,
            "collisions": collisions,
            "intervened": intervened,
            "acting": acting,
            "actions": applied,
        }
