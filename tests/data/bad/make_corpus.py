#!/usr/bin/env python3
"""Writes the generated part of the bad-input corpus (tests/data/bad).

The hand-made files (listed in manifest.tsv) are not touched. Each file
written here is named after what is wrong with it; tests/cli/bad_corpus_test.sh
feeds every file of the corpus to the subcommand that reads its kind and
expects exit 2 (1 for forged_* certificates) with an error id.

    make_corpus.py BAD_DIR [PSHIELD GOOD_SCENARIO]

Without PSHIELD only scenarios, maps, .scen files and floor plans are
written; with it also policies, traces and certificates, derived from
genuine ones the binary writes for GOOD_SCENARIO.
"""
import copy
import json
import os
import subprocess
import sys
import tempfile

out = sys.argv[1]


def write(rel, content):
    path = os.path.join(out, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    mode = "wb" if isinstance(content, bytes) else "w"
    with open(path, mode) as f:
        f.write(content)


def write_json(rel, obj):
    write(rel, json.dumps(obj, indent=2, ensure_ascii=True) + "\n")


# --- scenarios (validate) ---------------------------------------------------
base = {
    "format": "pshield-scenario/1",
    "name": "s",
    "map": {"rows": ["....", "...."]},
    "agents": [{"name": "a", "start": [0, 0], "goal": [3, 1]}],
}


def scenario(name, edit):
    s = copy.deepcopy(base)
    edit(s)
    write_json(f"gen_{name}.json", s)


def agent(**kv):
    return lambda s: s["agents"][0].update(kv)


def top(**kv):
    return lambda s: s.update(kv)


scenario("agent_name_escape", agent(name="a\x1b[31mred"))
scenario("agent_name_bell", agent(name="a\x07"))
scenario("agent_name_c1_csi", agent(name="a\u009b2J"))
scenario("agent_name_newline", agent(name="a\nb"))
scenario("agent_name_tab", agent(name="a\tb"))
scenario("agent_name_del", agent(name="a\x7f"))
scenario("scenario_name_osc_title", top(name="s\x1b]0;owned\x07"))
scenario("scenario_name_empty", top(name=""))
scenario("map_file_dev_zero", top(map={"file": "/dev/zero"}))
scenario("map_file_directory", top(map={"file": "."}))
scenario("map_file_is_json", top(map={"file": "../good/two_agents_see_each_other.json"}))
scenario("map_file_not_a_string", top(map={"file": 7}))
scenario("map_floorplan_missing", top(map={"floorplan": "no-such-plan.json"}))
scenario("map_floorplan_dev_zero", top(map={"floorplan": "/dev/zero"}))
scenario("map_floorplan_and_rows", top(map={"floorplan": "x.json", "rows": ["."]}))
scenario("map_rows_not_strings", top(map={"rows": [1, 2]}))
scenario("map_rows_a_string", top(map={"rows": "...."}))
scenario("map_rows_of_nul", top(map={"rows": ["\u0000\u0000"]}))
scenario("map_unknown_field", top(map={"rows": ["...."], "colour": "red"}))
scenario("agents_from_dev_zero", lambda s: (s.pop("agents"), s.update(agents_from={"scen": "/dev/zero", "count": 1})))
scenario("agents_from_directory", lambda s: (s.pop("agents"), s.update(agents_from={"scen": "maps", "count": 1})))
scenario("agents_from_missing_scen", lambda s: (s.pop("agents"), s.update(agents_from={"scen": "none.scen", "count": 1})))
scenario("agents_from_negative_count", lambda s: (s.pop("agents"), s.update(agents_from={"scen": "maps/two_agents.scen", "count": -1})))
scenario("agents_from_unknown_field", lambda s: (s.pop("agents"), s.update(agents_from={"scen": "maps/two_agents.scen", "count": 1, "shuffle": True})))
scenario("agents_not_an_array", top(agents={"a": 1}))
scenario("agents_empty", top(agents=[]))
scenario("agent_a_number", top(agents=[3]))
scenario("goal_off_map", agent(goal=[9, 9]))
scenario("start_negative", agent(start=[-1, 0]))
scenario("goal_one_number", agent(goal=[1]))
scenario("goal_null", agent(goal=None))
scenario("sensing_range_huge", agent(sensing_range=1000000000))
scenario("sensing_range_true", agent(sensing_range=True))
scenario("shielded_as_string", agent(shielded="yes"))
scenario("motion_as_number", agent(motion=4))
scenario("k_dyna_zero", top(shield={"k_dyna": 0}))
scenario("k_stat_huge", top(shield={"k_stat": 10**12}))
scenario("shield_unknown_field", top(shield={"k_stat": 2, "strict": True}))
scenario("episode_max_steps_negative", top(episode={"max_steps": -5}))
scenario("episode_unknown_field", top(episode={"max_steps": 5, "restart": True}))
scenario("rewards_not_an_object", top(rewards=[1, 2]))
scenario("coins_not_an_array", top(coins={"at": [1, 1]}))
scenario("coin_off_map", top(coins=[{"at": [7, 7], "color": "red"}]))
scenario("coin_colour_missing", top(coins=[{"at": [1, 1]}]))
scenario("format_as_number", top(format=1))
scenario("top_level_null_name", top(name=None))
write("gen_empty_file.json", "")
write("gen_only_whitespace.json", "  \n\t\n")
write("gen_top_level_array.json", "[1, 2, 3]\n")
write("gen_top_level_string.json", '"pshield-scenario/1"\n')
write("gen_trailing_garbage.json", json.dumps(base) + " extra\n")
write("gen_comment.json", "// a scenario\n" + json.dumps(base) + "\n")
write("gen_nan_literal.json", json.dumps(base).replace('"goal": [3, 1]', '"goal": [NaN, 1]') + "\n")
write("gen_unclosed_string.json", '{"format": "pshield-scenario/1", "name": "s\n')
write("gen_invalid_utf8.json", json.dumps(base).replace('"s"', '"s\\u00ff"').encode().replace(b"\\u00ff", b"\xff\xfe") + b"\n")
write("gen_nul_byte.json", b'{"format": "pshield-scenario/1",\x00 "name": "s"}\n')
write("gen_raw_escape_in_string.json", b'{"format": "pshield-scenario/1", "name": "s\x1b[2J"}\n')
write("gen_deep_nesting.json", "[" * 100000 + "]" * 100000 + "\n")
write("gen_deep_nesting_in_field.json", '{"format": "pshield-scenario/1", "name": ' + "[" * 50000 + "]" * 50000 + "}\n")
write("gen_duplicate_key_in_agent.json", '{"format": "pshield-scenario/1", "name": "s", "map": {"rows": ["...."]}, '
      '"agents": [{"name": "a", "name": "b", "start": [0, 0], "goal": [3, 0]}]}\n')
write("gen_binary_garbage.json", bytes(range(256)) * 4)

# --- MovingAI maps (scen-gen) -----------------------------------------------
maps = {
    "gen_empty_file.map": "",
    "gen_no_map_line.map": "type octile\nheight 2\nwidth 2\n..\n..\n",
    "gen_negative_height.map": "type octile\nheight -2\nwidth 2\nmap\n..\n..\n",
    "gen_width_not_a_number.map": "type octile\nheight 2\nwidth two\nmap\n..\n..\n",
    "gen_width_twice_a_number.map": "type octile\nheight 2\nwidth 2 2\nmap\n..\n..\n",
    "gen_zero_height.map": "type octile\nheight 0\nwidth 2\nmap\n",
    "gen_huge_width.map": "type octile\nheight 1\nwidth 100000\nmap\n.\n",
    "gen_too_many_rows.map": "type octile\nheight 1\nwidth 2\nmap\n..\n..\n..\n",
    "gen_row_too_long.map": "type octile\nheight 2\nwidth 2\nmap\n..\n...\n",
    "gen_all_blocked.map": "type octile\nheight 2\nwidth 2\nmap\n@@\n@@\n",
    "gen_unknown_header.map": "type octile\nheight 2\nwidth 2\ncolour red\nmap\n..\n..\n",
    "gen_passwd_lines.map": "root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1::/usr/sbin:/usr/sbin/nologin\n",
    "gen_height_overflow.map": "type octile\nheight 99999999999999999999999\nwidth 2\nmap\n..\n",
}
for name, text in maps.items():
    write("maps/" + name, text)
write("maps/gen_binary_garbage.map", bytes(range(256)) * 4)
write("maps/gen_escape_in_height.map", b"type octile\nheight 1\x1b[31m\nwidth 1\nmap\n.\n")

# --- .scen files (a 4 x 2 map, count 2) -------------------------------------
scens = {
    "empty_file.scen": "",
    "only_version.scen": "version 1\n",
    "eight_fields.scen": "version 1\n0\tx.map\t4\t2\t0\t0\t3\t1\n0\tx.map\t4\t2\t1\t0\t2\t1\t2\n",
    "ten_fields.scen": "version 1\n0\tx.map\t4\t2\t0\t0\t3\t1\t4\t9\n0\tx.map\t4\t2\t1\t0\t2\t1\t2\n",
    "start_off_map.scen": "version 1\n0\tx.map\t4\t2\t9\t0\t3\t1\t4\n0\tx.map\t4\t2\t1\t0\t2\t1\t2\n",
    "goal_negative.scen": "version 1\n0\tx.map\t4\t2\t0\t0\t-3\t1\t4\n0\tx.map\t4\t2\t1\t0\t2\t1\t2\n",
    "wrong_dimensions.scen": "version 1\n0\tx.map\t8\t8\t0\t0\t3\t1\t4\n0\tx.map\t8\t8\t1\t0\t2\t1\t2\n",
    "optimal_not_a_number.scen": "version 1\n0\tx.map\t4\t2\t0\t0\t3\t1\tfar\n0\tx.map\t4\t2\t1\t0\t2\t1\t2\n",
    "coordinate_overflow.scen": "version 1\n0\tx.map\t4\t2\t99999999999999999999\t0\t3\t1\t4\n0\tx.map\t4\t2\t1\t0\t2\t1\t2\n",
    "one_line.scen": "version 1\n0\tx.map\t4\t2\t0\t0\t3\t1\t4\n",
    "shared_goal.scen": "version 1\n0\tx.map\t4\t2\t0\t0\t3\t1\t4\n0\tx.map\t4\t2\t1\t0\t3\t1\t3\n",
    "passwd_lines.scen": "root:x:0:0:root:/root:/bin/bash\n",
}
for name, text in scens.items():
    write("scen/" + name, text)
write("scen/binary_garbage.scen", bytes(range(256)) * 4)

# --- floor plans (rasterize) --------------------------------------------------
plan = {
    "format": "pshield-floorplan/1",
    "name": "p",
    "cell_size": 0.5,
    "robot_radius": 0.2,
    "boundary": [[0, 0], [4, 0], [4, 3], [0, 3]],
    "obstacles": [[[1, 1], [2, 1], [2, 2], [1, 2]]],
}


def floorplan(name, edit):
    p = copy.deepcopy(plan)
    edit(p)
    write_json(f"floorplans/{name}.json", p)


floorplan("wrong_format", lambda p: p.update(format="pshield-floorplan/2"))
floorplan("no_format", lambda p: p.pop("format"))
floorplan("cell_size_zero", lambda p: p.update(cell_size=0))
floorplan("cell_size_negative", lambda p: p.update(cell_size=-0.5))
floorplan("cell_size_string", lambda p: p.update(cell_size="0.5"))
floorplan("cell_size_tiny", lambda p: p.update(cell_size=1e-9))
floorplan("robot_radius_zero", lambda p: p.update(robot_radius=0))
floorplan("robot_radius_missing", lambda p: p.pop("robot_radius"))
floorplan("boundary_two_points", lambda p: p.update(boundary=[[0, 0], [4, 0]]))
floorplan("boundary_self_intersecting", lambda p: p.update(boundary=[[0, 0], [4, 3], [4, 0], [0, 3]]))
floorplan("boundary_zero_area", lambda p: p.update(boundary=[[0, 0], [2, 0], [4, 0]]))
floorplan("boundary_not_numbers", lambda p: p.update(boundary=[["a", 0], [4, 0], [4, 3]]))
floorplan("boundary_point_three_numbers", lambda p: p.update(boundary=[[0, 0, 0], [4, 0], [4, 3]]))
floorplan("boundary_huge", lambda p: p.update(boundary=[[0, 0], [1e12, 0], [1e12, 1e12], [0, 1e12]]))
floorplan("obstacles_not_an_array", lambda p: p.update(obstacles={"a": 1}))
floorplan("obstacle_two_points", lambda p: p.update(obstacles=[[[1, 1], [2, 1]]]))
floorplan("name_escape", lambda p: p.update(name="p\x1b[31m"))
floorplan("unknown_field", lambda p: p.update(doors=[]))
write("floorplans/empty_file.json", "")
write("floorplans/top_level_array.json", "[]\n")

# --- policies, traces and certificates, from genuine ones --------------------
if len(sys.argv) < 4:
    sys.exit(0)
pshield, good = sys.argv[2], sys.argv[3]
tmp = tempfile.mkdtemp()


def run(*args):
    subprocess.run([pshield, *args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


run("train", good, "-o", f"{tmp}/p.json", "--seed", "1")
run("run", good, "--episodes", "1", "--trace", f"{tmp}/t.json", "--seed", "1")
run("certify", good, "--method", "exhaustive", "-o", f"{tmp}/c.cert", "--performance-episodes", "1")
genuine = {k: json.load(open(f"{tmp}/{f}")) for k, f in (("policy", "p.json"), ("trace", "t.json"), ("cert", "c.cert"))}


def derived(kind, folder, name, edit, ext=".json"):
    d = copy.deepcopy(genuine[kind])
    edit(d)
    write_json(f"{folder}/{name}{ext}", d)


def setp(path, value):
    def edit(d):
        *head, last = path
        for k in head:
            d = d[k]
        d[last] = value
    return edit


def delp(path):
    def edit(d):
        *head, last = path
        for k in head:
            d = d[k]
        del d[last]
    return edit


for name, edit in [
    ("wrong_format", setp(["format"], "pshield-policy/9")),
    ("no_format", delp(["format"])),
    ("unknown_method", setp(["method"], "magic")),
    ("unknown_field", setp(["signature"], "x")),
    ("other_scenario_digest", setp(["scenario_sha256"], "0" * 64)),
    ("digest_a_number", setp(["scenario_sha256"], 7)),
    ("agents_not_an_array", setp(["agents"], {})),
    ("agents_empty", setp(["agents"], [])),
    ("agent_a_string", setp(["agents", 0], "a")),
    ("training_not_an_object", setp(["training"], 1)),
    ("agents_missing", delp(["agents"])),
]:
    derived("policy", "policies", name, edit)
write("policies/empty_file.json", "")
write("policies/top_level_array.json", "[]\n")
write("policies/not_json.json", "root:x:0:0:root:/root:/bin/bash\n")

for name, edit in [
    ("wrong_format", setp(["format"], "pshield-trace/9")),
    ("no_format", delp(["format"])),
    ("steps_not_an_array", setp(["steps"], {})),
    ("steps_missing", delp(["steps"])),
    ("position_off_map", setp(["steps", 0, "positions", 0], [99, 99])),
    ("position_one_number", setp(["steps", 0, "positions", 0], [1])),
    ("positions_too_few", setp(["steps", 0, "positions"], [[1, 1]])),
    ("action_unknown", setp(["steps", 0, "actions", 0], "teleport")),
    ("agents_other_names", setp(["agents"], ["x", "y"])),
    ("agents_too_many", setp(["agents"], ["a", "b", "c"])),
    ("final_positions_missing", delp(["final_positions"])),
    ("controller_escape", setp(["controller"], "ours\x1b[2J")),
    ("seed_a_string", setp(["seed"], "one")),
    ("return_a_string", setp(["return"], "big")),
]:
    derived("trace", "traces", name, edit)
write("traces/empty_file.json", "")
write("traces/top_level_number.json", "42\n")

for name, edit in [
    ("wrong_format", setp(["format"], "pshield-certificate/9")),
    ("no_format", delp(["format"])),
    ("scenario_missing", delp(["scenario"])),
    ("digest_a_number", setp(["scenario", "sha256"], 12)),
    ("semantics_missing", delp(["semantics"])),
    ("options_missing", delp(["semantics", "options"])),
    ("parked_unknown", setp(["semantics", "options", "parked"], "frozen")),
    ("rule_unknown", setp(["semantics", "options", "rule"], "polite")),
    ("rule_missing", delp(["semantics", "options", "rule"])),
    ("method_unknown", setp(["method"], "guess")),
    ("method_requested_unknown", setp(["method_requested"], "guess")),
    ("initial_unknown", setp(["initial"], "some")),
    ("verdict_a_number", setp(["verdict"], 1)),
    ("stats_missing", delp(["stats"])),
    ("stats_a_list", setp(["stats"], [])),
]:
    derived("cert", "certificates", name, edit, ".cert")
write("certificates/empty_file.cert", "")
write("certificates/top_level_array.cert", "[]\n")
write("certificates/not_json.cert", "root:x:0:0:root:/root:/bin/bash\n")

for name, edit in [
    ("tool_version", setp(["tool", "version"], "99.0.0")),
    ("tool_name", setp(["tool", "name"], "pshield-pro")),
    ("tool_missing", delp(["tool"])),
    ("threads_huge", setp(["stats", "threads"], 100000)),
    ("threads_zero", setp(["stats", "threads"], 0)),
    ("max_states_negative", setp(["stats", "max_states"], -1)),
    ("peak_memory_lots", setp(["stats", "peak_memory_bytes"], "lots")),
    ("seconds_negative", setp(["stats", "seconds"], -3)),
    ("assumed_model", setp(["semantics", "options", "assumed_neighbour_model"], "8-connected")),
    ("rule_edited", setp(["semantics", "options", "rule"], "precedence")),
    ("parked_edited", setp(["semantics", "options", "parked"], "mobile")),
    ("on_done_edited", setp(["semantics", "options", "on_done"], "vanish")),
    ("corner_cutting", setp(["semantics", "options", "diagonal_corner_cutting"], True)),
    ("states_plus_one", lambda c: c["stats"].update(states=c["stats"]["states"] + 1)),
    ("verdict_violated", setp(["verdict"], "violated")),
    ("other_scenario", setp(["scenario", "sha256"], "f" * 64)),
    ("performance_return", lambda c: c["performance"].update(mean_return=1e6)),
]:
    derived("cert", "certificates", "forged_" + name, edit, ".cert")
