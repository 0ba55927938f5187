#!/usr/bin/env python3
"""Checks docs/formats/scenario.schema.json against the scenarios we ship.

Every shipped example and every good test scenario must pass the schema, and
the bad scenarios listed in SCHEMA_MUST_REJECT (structural errors that a
schema can see) must fail it: a checker that accepts everything would not
pass this test.
"""
import json
import pathlib
import sys

import jsonschema

SCHEMA_MUST_REJECT = [
    "unknown_top_field.json", "unknown_agent_field.json", "name_wrong_type.json",
    "start_as_string.json", "start_three_numbers.json", "start_fractional.json",
    "missing_format.json", "wrong_format_version.json", "missing_scenario_name.json",
    "missing_start.json", "negative_sensing_range.json", "fractional_sensing_range.json",
    "max_steps_zero.json", "k_stat_as_string.json", "no_agents.json",
    "agents_and_agents_from.json", "unknown_motion_model.json", "unknown_on_done.json",
    "coin_unknown_colour.json", "agent_unknown_colour.json", "map_rows_and_file.json",
    "agent_goal_and_coins.json", "reward_not_a_number.json", "reward_unknown_field.json",
    "map_not_an_object.json", "empty_rows.json", "empty_row_string.json",
    "bad_map_character.json", "scen_count_zero.json", "unknown_parked.json", "unknown_rule.json",
    "unknown_actions.json",
]


def main() -> int:
    root = pathlib.Path(sys.argv[1])
    schema = json.loads((root / "docs/formats/scenario.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    failures = []
    # Every scenario the project ships (floor plans are another format).
    good = sorted(p for p in (root / "examples").rglob("*.json") if "floorplans" not in p.parts)
    good += sorted((root / "tests/data/good").rglob("*.json"))
    for path in good:
        errors = list(validator.iter_errors(json.loads(path.read_text())))
        if errors:
            failures.append(f"{path}: rejected by the schema: {errors[0].message}")
    for name in SCHEMA_MUST_REJECT:
        path = root / "tests/data/bad" / name
        if not list(validator.iter_errors(json.loads(path.read_text()))):
            failures.append(f"{path}: accepted by the schema, but it is malformed")
    for f in failures:
        print(f)
    print(f"schema: {len(good)} good files, {len(SCHEMA_MUST_REJECT)} bad files, {len(failures)} failures")
    return 1 if failures or len(good) < 6 else 0


if __name__ == "__main__":
    sys.exit(main())
