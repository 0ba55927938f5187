#!/usr/bin/env python3
"""The Python environment's time per joint step beside the C++ simulator's,
in one run (docs/benchmarks.md "Python environment").

A fleet from `pshield scen-gen` on a MovingAI map (default: 1000 agents on
Berlin_1_256, seed 7, sensing range 2) runs one episode of --steps joint
steps with each method, three ways, each --repeat times, alternating:
  cxx:   the CLI's simulator, run_episode, with the method's controller
         (Policy.run_episode: what `pshield run` executes), wall time,
         without recording a trace;
  dict:  pshield.ParallelEnv.step(dict) with Policy.act(dict), wall time
         of the whole Python loop;
  array: ParallelEnv.step_array with Policy.act_array.
For reference it also runs the CLI binary once per method (`pshield run
--json`) and shows its t_step_mean_s, the decisions of a joint step (no T,
no observation rows), beside the same figure of the module's run_episode:
the compiled-in simulator is as fast as the CLI's.
The three must give the same final positions (the same trace); the script
fails otherwise. Usage:
  PYTHONPATH=build/python python3 bench/python_env.py --cli build/cli/pshield
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import pshield


def env_loop(env, pol, seed, arrays):
    t0 = time.perf_counter()
    obs, _ = env.reset(seed=seed)
    pol.reset(seed)
    if arrays:
        acting = np.ones(env.num_agents_total, bool)
        while env.agents:
            r = env.step_array(pol.act_array(env.observations_array(), acting))
            acting = ~(r["terminations"] | r["truncations"]) & acting
    else:
        while env.agents:
            obs, _, _, _, _ = env.step(pol.act(obs))
            obs = {a: obs[a] for a in env.agents}
    return time.perf_counter() - t0, env.t, env.state().tolist()


def cli_decisions(args, scenario_file, method):
    """`pshield run --json`'s t_step_mean_s for the same episode, or None
    when the binary's output is not what this script reads."""
    env = dict(os.environ, PSHIELD_MAP_PATH=os.path.dirname(os.path.abspath(args.map)))
    r = subprocess.run([args.cli, "run", scenario_file, "--method", method, "--episodes", "1", "--seed",
                        str(args.seed), "--json", "--quiet"], capture_output=True, text=True, env=env)
    try:
        return float(json.loads(r.stdout)["episodes"][0]["t_step_mean_s"])
    except (ValueError, KeyError, IndexError, TypeError):
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", required=True, help="the pshield binary (for scen-gen)")
    ap.add_argument("--map", default=os.path.join(os.path.dirname(__file__), "..", "data", "movingai",
                                                  "Berlin_1_256.map"))
    ap.add_argument("--agents", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=30, help="joint steps per episode (the scenario's max_steps)")
    ap.add_argument("--methods", default="ours,random")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="pshield-bench-")
    scen = os.path.join(work, "fleet.scen")
    subprocess.run([args.cli, "scen-gen", args.map, "-n", str(args.agents), "--seed", "7", "-o", scen, "--quiet"],
                   check=True)
    scenario_file = os.path.join(work, "fleet.json")
    with open(scenario_file, "w") as f:
        json.dump({"format": "pshield-scenario/1", "name": f"bench-{args.agents}",
                   "map": {"file": os.path.basename(args.map)},
                   "agents_from": {"scen": "fleet.scen", "count": args.agents, "sensing_range": 2},
                   "episode": {"max_steps": args.steps}}, f)
    sc = pshield.load_scenario(scenario_file, map_path=[os.path.dirname(os.path.abspath(args.map))])
    rows = []
    for method in args.methods.split(","):
        pol = pshield.policy(method, sc, seed=args.seed)
        times = {"cxx": [], "dict": [], "array": []}
        steps = None
        # The trace (for the comparison) costs time to record: timed runs go without.
        final = pol.run_episode(seed=args.seed, trace=True)["trace"]["final_positions"]
        for _ in range(args.repeat):
            ref = pol.run_episode(seed=args.seed)
            times["cxx"].append(ref["wall_s"] / ref["joint_steps"])
            for kind in ("dict", "array"):
                seconds, steps, positions = env_loop(pshield.ParallelEnv(sc), pol, args.seed, kind == "array")
                if positions != final or steps != ref["joint_steps"]:
                    sys.exit(f"FAIL: {method} {kind}: the environment's episode differs from run_episode's")
                times[kind].append(seconds / steps)
        med = {k: statistics.median(v) for k, v in times.items()}
        dep = ref["t_dep_s"] / ref["joint_steps"]
        cli_dep = cli_decisions(args, scenario_file, method)
        rows.append({"method": method, "agents": args.agents, "joint_steps": steps,
                     "cxx_ms": 1e3 * med["cxx"], "dict_ms": 1e3 * med["dict"], "array_ms": 1e3 * med["array"],
                     "dict_ratio": med["dict"] / med["cxx"], "array_ratio": med["array"] / med["cxx"],
                     "pretrain_s": pol.pretrain_seconds, "cxx_decisions_ms": 1e3 * dep,
                     "cli_decisions_ms": None if cli_dep is None else 1e3 * cli_dep})
    if args.json:
        print(json.dumps({"map": os.path.basename(args.map), "repeat": args.repeat, "rows": rows}, indent=2))
    else:
        print(f"{os.path.basename(args.map)}, {args.agents} agents, {args.steps} steps, median of {args.repeat}")
        print(f"  {'method':8} {'C++ ms/step':>12} {'dict ms/step':>13} {'ratio':>6} {'array ms/step':>14} {'ratio':>6}")
        for r in rows:
            print(f"  {r['method']:8} {r['cxx_ms']:12.3f} {r['dict_ms']:13.3f} {r['dict_ratio']:6.2f}"
                  f" {r['array_ms']:14.3f} {r['array_ratio']:6.2f}")
        print("  decisions only (t_step_mean_s), run_episode in the module / the pshield binary:")
        for r in rows:
            cli = "n/a" if r["cli_decisions_ms"] is None else f"{r['cli_decisions_ms']:.3f}"
            print(f"  {r['method']:8} {r['cxx_decisions_ms']:12.3f} {cli:>13}")


if __name__ == "__main__":
    main()
