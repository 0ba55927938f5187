"""pshield from Python: scenarios, the verified decentralized shield,
certificates, and a PettingZoo-style parallel environment in which every
action passes that same shield (docs/python.md).

    import pshield
    scenario = pshield.load_scenario("examples/exp1-narrow-corridor.json")
    cert = pshield.certify(scenario)                  # the JSON `pshield certify` writes, as a dict
    env = pshield.ParallelEnv(scenario)
    observations, infos = env.reset(seed=1)
"""

import os
from dataclasses import dataclass, field

from . import _numpy
from ._numpy import LazyNumpy, is_integer

np = LazyNumpy(globals())

from . import _pshield
from ._errors import ArgumentError, CertificateError, Error, LimitError, PolicyError, ScenarioError
from .env import ParallelEnv, _check_scenario
from .policy import METHODS, Policy, policy
from .spaces import Box, Discrete

Scenario = _pshield.Scenario
Rng = _pshield.Rng
ACTIONS = _pshield.ACTIONS
__version__ = _pshield.VERSION

__all__ = [
    "ACTIONS", "ArgumentError", "Box", "CertificateError", "CheckResult", "Discrete", "Error", "LimitError",
    "METHODS", "ParallelEnv", "Policy", "PolicyError", "Rng", "Scenario", "ScenarioError", "Shield", "certify",
    "check_certificate", "load_scenario", "parse_scenario", "policy",
]


def _path(value, name):
    if isinstance(value, (str, os.PathLike)):
        return os.fspath(value)
    raise ArgumentError(f"{name}: expected a path (str or os.PathLike), got {type(value).__name__}")


def _map_path(map_path):
    if map_path is None:
        return None
    if isinstance(map_path, (str, os.PathLike)):
        return [_path(d, "map_path") for d in os.fspath(map_path).split(os.pathsep) if d]
    if isinstance(map_path, (list, tuple)):
        return [_path(d, "map_path") for d in map_path]
    raise ArgumentError(f"map_path: expected a folder or a list of folders, got {type(map_path).__name__}")


def load_scenario(path, map_path=None):
    """Loads and validates a pshield-scenario/1 file. Maps and .scen files it
    names are looked up in its folder, then in ``map_path`` (a folder, a
    list of folders, or os.pathsep-separated), then on PSHIELD_MAP_PATH.
    Raises ScenarioError with the CLI's id, file and pointer."""
    return _pshield.load_scenario(_path(path, "path"), _map_path(map_path))


def parse_scenario(text, name="<string>", base_dir=".", map_path=None):
    """The same from JSON text; ``name`` names it in errors, relative map
    names are looked up in ``base_dir`` first."""
    if not isinstance(text, str):
        raise ArgumentError(f"text: expected a str, got {type(text).__name__}")
    if not isinstance(name, str):
        raise ArgumentError(f"name: expected a str, got {type(name).__name__}")
    return _pshield.parse_scenario(text, name, _path(base_dir, "base_dir"), _map_path(map_path))


class Shield:
    """The deployed shield phi_i of every agent of a scenario (the one
    implementation, synth/shield.hpp), vectorised over agents.

    Arguments, for a scenario of n agents and C coins:
      positions: int array (n, 2), each agent's (x, y), free cells of the map
      actions:   int array (n,), 0 stay, 1 up, 2 down, 3 left, 4 right,
                 5 up_left, 6 up_right, 7 down_left, 8 down_right (an agent's
                 own motion model's actions only)
      coins:     optional int/bool array (C,), 1 while a coin is present (default all)
      on_grid:   optional int/bool array (n,), 0 for a vanished agent (default all 1)
    Each agent is judged on its own observation of that joint state.
    """

    def __init__(self, scenario):
        self.scenario = _check_scenario(scenario)
        _numpy.require()

    def filter(self, positions, actions, coins=None, on_grid=None):
        """phi_i for every agent: int64 array (n,), the action where it is
        safe, 0 (stay) where it is not (vanished agents: 0)."""
        return _pshield._shield_filter(self.scenario, positions, actions, _bits(coins), _bits(on_grid))[0]

    def is_safe(self, positions, actions, coins=None, on_grid=None):
        """varphi_i for every agent: bool array (n,)."""
        return _pshield._shield_filter(self.scenario, positions, actions, _bits(coins), _bits(on_grid))[1]

    def allowed(self, positions, coins=None, on_grid=None):
        """Every action varphi_i allows: bool array (n, 9), [i, a] for action a
        (actions an agent does not have are False; stay is always True)."""
        return _pshield._shield_allowed(self.scenario, positions, _bits(coins), _bits(on_grid))


def _bits(x):
    if x is None:
        return None
    a = np.asarray(x)
    return a.astype(np.int64) if a.dtype == bool else a


def certify(scenario, method="auto", initial="given", max_states=2**32, threads=1, performance_episodes=3,
            performance_seed=1):
    """``pshield certify`` as a function: proves that the composed shields
    never leave the safe set, or finds the shortest counterexample, and
    returns the pshield-certificate/1 as a dict (verdict in
    ``cert["verdict"]``: certified, violated or inconclusive). ``method``:
    auto, exhaustive or compositional; ``initial``: given or all. Raises
    LimitError (pshield.verify.E001) when the exhaustive check would pass
    ``max_states``."""
    _check_scenario(scenario)
    for name, v, lo, hi in (("max_states", max_states, 1, 2**64 - 1), ("threads", threads, 1, 256),
                            ("performance_episodes", performance_episodes, 0, 1000),
                            ("performance_seed", performance_seed, 0, 2**64 - 1)):
        if not is_integer(v) or not lo <= v <= hi:
            raise ArgumentError(f"{name}: expected an integer in [{lo}, {hi}], got {v!r}")
    for name, v in (("method", method), ("initial", initial)):
        if not isinstance(v, str):
            raise ArgumentError(f"{name}: expected a string, got {v!r}")
    return _pshield._certify(scenario, method, initial, int(max_states), int(threads), int(performance_episodes),
                             int(performance_seed))


@dataclass
class CheckResult:
    """What check_certificate found: ``ok`` (the certificate's claims hold),
    its ``verdict`` (certified only proves something when ok), the
    ``problems`` found, and whether it is for ``other_scenario``.
    ``bool(result)`` is True only for a right certificate that certifies."""

    ok: bool
    verdict: str
    problems: list = field(default_factory=list)
    other_scenario: bool = False

    def __bool__(self):
        return self.ok and self.verdict == "certified"


def check_certificate(certificate, scenario, strict=False, file="<certificate>"):
    """``pshield check-cert``: re-checks a certificate (a dict, or the path of
    a certificate file) against a scenario by re-deriving it (digests,
    options, verdict, figures, the counterexample replayed, the performance
    evidence re-run). Returns a CheckResult; with ``strict=True`` a wrong
    certificate raises CertificateError with ``.problems``. A malformed one
    always raises CertificateError (pshield.cert.E001)."""
    _check_scenario(scenario)
    if not isinstance(file, str):
        raise ArgumentError(f"file: expected a str, got {type(file).__name__}")
    if isinstance(certificate, (str, os.PathLike)):
        import json

        file = os.fspath(certificate)
        try:
            with open(file, encoding="utf-8") as f:
                certificate = json.load(f)
        except OSError as e:
            raise Error("pshield.io.E001", f"cannot read: {e.strerror}", file=file) from None
        except (ValueError, RecursionError) as e:
            raise Error("pshield.json.E001", f"not JSON: {e}", file=file) from None
    elif not isinstance(certificate, dict):
        raise ArgumentError(f"certificate: expected a dict or a path, got {type(certificate).__name__}")
    ok, verdict, problems, other = _pshield._check_certificate(certificate, scenario, file)
    result = CheckResult(ok, verdict, list(problems), other)
    if strict and not ok:
        raise CertificateError("pshield.python.E002", "the certificate does not hold: " + "; ".join(problems),
                               file=file, problems=problems)
    return result
