# python.api: scenarios and their errors, the shield, certificates.
import copy
import json
import re
import subprocess
import sys

import numpy as np
import pytest

import pshield
from conftest import example

CORRIDOR = example("examples/exp1-narrow-corridor.json")
SEE = example("tests/data/good/two_agents_see_each_other.json")
BLIND = example("tests/data/good/blind_agents_two_apart_collide.json")


def test_scenario_properties():
    sc = pshield.load_scenario(CORRIDOR)
    assert sc.name == "exp1-narrow-corridor"
    assert sc.agents == ["red", "green"] and sc.num_agents == 2
    assert (sc.width, sc.height) == (9, 9)
    assert sc.starts.tolist() == [[1, 1], [1, 7]]
    assert sc.goals.tolist() == [[7, 5], [7, 3]]
    assert sc.blocked.shape == (9, 9) and sc.blocked[0, 0] and not sc.blocked[1, 1]
    assert sc.num_actions.tolist() == [5, 5]
    assert sc.horizons == (7, 4)
    assert sc.to_json()["name"] == sc.name
    assert "2 agents" in repr(sc)


def cli_error_id(cli, path):
    r = subprocess.run([cli, "validate", path], capture_output=True, text=True)
    assert r.returncode == 2
    return re.search(r"pshield\.[a-z]+\.E\d{3}", r.stderr + r.stdout).group(0)


@pytest.mark.parametrize("name", ["agent_on_wall.json", "duplicate_agent_name.json", "agent_off_map.json",
                                  "duplicate_key.json", "empty_rows.json"])
def test_bad_scenario_has_the_cli_id(cli, name):
    path = example("tests/data/bad/" + name)
    with pytest.raises(pshield.ScenarioError) as e:
        pshield.load_scenario(path)
    assert isinstance(e.value, pshield.Error)
    assert re.fullmatch(r"pshield\.[a-z]+\.E\d{3}", e.value.id)
    assert e.value.id == cli_error_id(cli, path)
    assert e.value.file.endswith(name) and e.value.message
    assert e.value.id in str(e.value)


def test_blocked_start_names_the_field():
    with pytest.raises(pshield.ScenarioError) as e:
        pshield.load_scenario(example("tests/data/bad/agent_on_wall.json"))
    assert e.value.id == "pshield.scenario.E012"
    assert e.value.pointer.startswith("/agents/")


def test_missing_file_and_bad_arguments(tmp_path):
    with pytest.raises(pshield.Error) as e:
        pshield.load_scenario(tmp_path / "nope.json")
    assert e.value.id.startswith("pshield.io.")
    with pytest.raises(pshield.Error) as e:
        pshield.load_scenario(tmp_path)  # a directory is refused, never read
    assert e.value.id == "pshield.io.E002"
    for bad in (None, 3, b"x.json", ["x"]):
        with pytest.raises(pshield.ArgumentError) as e:
            pshield.load_scenario(bad)
        assert e.value.id == "pshield.python.E001"
        assert isinstance(e.value, (TypeError, ValueError))
    with pytest.raises(pshield.ArgumentError):
        pshield.load_scenario(CORRIDOR, map_path=5)


def test_floor_plan_maps_load_as_in_the_cli():
    sc = pshield.load_scenario(example("examples/warehouse.json"))
    assert sc.num_agents > 0 and sc.blocked.any()


def test_parse_scenario_from_text():
    text = open(SEE).read()
    sc = pshield.parse_scenario(text, "see.json")
    assert sc.agents == ["a", "b"]
    with pytest.raises(pshield.ScenarioError) as e:
        pshield.parse_scenario('{"format": "pshield-scenario/1", "name": "x"', "broken.json")
    assert e.value.id == "pshield.json.E001" and e.value.file == "broken.json"


def test_filter_stops_agents_walking_into_each_other():
    sc = pshield.load_scenario(SEE)
    shield = pshield.Shield(sc)
    positions = np.array([[1, 1], [3, 1]])
    toward = np.array([4, 3])  # a right, b left: both into (2, 1)
    assert shield.is_safe(positions, toward).tolist() == [False, False]
    assert shield.filter(positions, toward).tolist() == [0, 0]
    away = np.array([2, 4])  # a down is a wall? (1, 2) is free; b right
    assert shield.filter(positions, away).tolist() == [2, 4]
    allowed = shield.allowed(positions)
    assert allowed.shape == (2, 9) and allowed.dtype == bool
    assert allowed[:, 0].all() and not allowed[0, 4] and not allowed[:, 5:].any()


def test_filter_agrees_with_allowed_everywhere():
    sc = pshield.load_scenario(SEE)
    shield = pshield.Shield(sc)
    free = [(x, y) for y in range(sc.height) for x in range(sc.width) if not sc.blocked[y, x]]
    for p in free[:6]:
        for q in free[-6:]:
            if p == q:
                continue
            pos = np.array([p, q])
            allowed = shield.allowed(pos)
            for a in range(5):
                acts = np.array([a, a])
                safe = shield.is_safe(pos, acts)
                assert safe.tolist() == allowed[:, a].tolist()
                assert shield.filter(pos, acts).tolist() == [a if s else 0 for s in safe]


@pytest.mark.parametrize("positions, actions", [
    ([[1, 1]], [0, 0]),                 # too few agents
    ([[1, 1], [3, 1]], [0]),            # too few actions
    ([[1.0, 1.0], [3, 1]], [0, 0]),     # floats
    ([[1, 1], [3, 1]], [0.5, 0]),
    ([[1, 1], [3, 1]], ["up", 0]),
    ([[1, 1], [3, 1]], [9, 0]),         # not an action
    ([[1, 1], [3, 1]], [5, 0]),         # a diagonal for a 4-connected agent
    ([[1, 1], [3, 1]], [-1, 0]),
    ([[0, 0], [3, 1]], [0, 0]),         # a wall
    ([[1, 1], [99, 1]], [0, 0]),        # off the map
    ([[1, 1], [2**62, 1]], [0, 0]),
    ("no", [0, 0]),
    (None, [0, 0]),
])
def test_shield_rejects_bad_input(positions, actions):
    shield = pshield.Shield(pshield.load_scenario(SEE))
    with pytest.raises(pshield.ArgumentError):
        shield.filter(positions, actions)
    with pytest.raises(pshield.ArgumentError):
        shield.is_safe(positions, actions)


def test_shield_needs_a_scenario():
    with pytest.raises(pshield.ArgumentError):
        pshield.Shield("examples/exp1-narrow-corridor.json")


def test_certify_and_check():
    sc = pshield.load_scenario(CORRIDOR)
    cert = pshield.certify(sc, method="exhaustive", performance_episodes=1)
    assert cert["format"] == "pshield-certificate/1"
    assert cert["verdict"] == "certified"
    result = pshield.check_certificate(cert, sc)
    assert result.ok and result.verdict == "certified" and not result.problems and bool(result)
    json.dumps(cert)  # plain JSON types


def test_certificate_matches_the_cli(cli, tmp_path):
    out = tmp_path / "exp1.cert"
    subprocess.run([cli, "certify", CORRIDOR, "-o", str(out), "--method", "exhaustive", "--quiet"], check=True)
    from_cli = json.loads(out.read_text())
    from_py = pshield.certify(pshield.load_scenario(CORRIDOR), method="exhaustive")
    volatile = {"seconds", "peak_memory_bytes", "t_pre_s", "t_dep_s", "t_step_mean_s", "t_step_max_s", "created"}

    def strip(j):
        if isinstance(j, dict):
            return {k: strip(v) for k, v in j.items() if k not in volatile}
        if isinstance(j, list):
            return [strip(v) for v in j]
        return j

    assert strip(from_py) == strip(from_cli)
    # and the CLI accepts the Python certificate
    py_file = tmp_path / "py.cert"
    py_file.write_text(json.dumps(from_py))
    subprocess.run([cli, "check-cert", str(py_file), CORRIDOR, "--quiet"], check=True)
    assert pshield.check_certificate(py_file, pshield.load_scenario(CORRIDOR)).ok


def test_violated_scenario_has_a_counterexample():
    sc = pshield.load_scenario(BLIND)
    cert = pshield.certify(sc, performance_episodes=0)
    assert cert["verdict"] == "violated"
    assert pshield.check_certificate(cert, sc).ok
    assert not pshield.check_certificate(cert, sc)  # right, but it certifies nothing


def test_forged_certificates_fail():
    sc = pshield.load_scenario(BLIND)
    cert = pshield.certify(sc, performance_episodes=0)
    forged = copy.deepcopy(cert)
    forged["verdict"] = "certified"
    forged.pop("counterexample", None)
    result = pshield.check_certificate(forged, sc)
    assert not result.ok and result.problems
    with pytest.raises(pshield.CertificateError) as e:
        pshield.check_certificate(forged, sc, strict=True)
    assert e.value.problems and e.value.id == "pshield.python.E002"
    # a certificate for another scenario
    other = pshield.load_scenario(SEE)
    r = pshield.check_certificate(cert, other)
    assert not r.ok and r.other_scenario


def test_edited_figure_fails():
    sc = pshield.load_scenario(CORRIDOR)
    cert = pshield.certify(sc, method="exhaustive", performance_episodes=0)
    cert["stats"]["states"] += 1
    assert not pshield.check_certificate(cert, sc).ok


def test_malformed_certificates_raise():
    sc = pshield.load_scenario(CORRIDOR)
    with pytest.raises(pshield.CertificateError) as e:
        pshield.check_certificate({"format": "pshield-certificate/1"}, sc)
    assert e.value.id == "pshield.cert.E001"
    for bad in (None, 3, [1, 2]):
        with pytest.raises(pshield.ArgumentError):
            pshield.check_certificate(bad, sc)
    with pytest.raises(pshield.ArgumentError):
        pshield.check_certificate({"x": object()}, sc)
    with pytest.raises(pshield.ArgumentError):
        pshield.check_certificate({"x": float("nan")}, sc)


def test_certify_rejects_bad_arguments():
    sc = pshield.load_scenario(CORRIDOR)
    for kwargs in ({"method": "fast"}, {"method": 3}, {"initial": "some"}, {"threads": 0}, {"threads": "2"},
                   {"max_states": -1}, {"performance_episodes": -1}):
        with pytest.raises(pshield.ArgumentError):
            pshield.certify(sc, **kwargs)
    with pytest.raises(pshield.ArgumentError):
        pshield.certify(CORRIDOR)


def test_budget_is_a_limit_error():
    sc = pshield.load_scenario(CORRIDOR)
    with pytest.raises(pshield.LimitError) as e:
        pshield.certify(sc, method="exhaustive", max_states=10, performance_episodes=0)
    assert e.value.id == "pshield.verify.E001"


def test_import_without_numpy(source):
    # import pshield, scenarios and certificates need no numpy; arrays say what is missing.
    code = (
        "import sys; sys.modules['numpy'] = None\n"
        "import pshield\n"
        f"sc = pshield.load_scenario({CORRIDOR!r})\n"
        "print(sc.agents, pshield.certify(sc, performance_episodes=0)['verdict'])\n"
        "try:\n"
        "    pshield.ParallelEnv(sc)\n"
        "except ImportError as e:\n"
        "    print('ImportError', e)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "['red', 'green'] certified" in r.stdout
    assert "ImportError" in r.stdout and "python3-numpy" in r.stdout
