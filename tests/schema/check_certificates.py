#!/usr/bin/env python3
"""Checks certificates written by `pshield certify` against
docs/formats/certificate.schema.json, and that the schema rejects a broken
one. Usage: check_certificates.py SOURCE_DIR CERT..."""
import copy
import json
import pathlib
import sys

import jsonschema


def main() -> int:
    root = pathlib.Path(sys.argv[1])
    schema = json.loads((root / "docs/formats/certificate.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    v = jsonschema.Draft202012Validator(schema)
    failures = 0
    for f in sys.argv[2:]:
        cert = json.loads(pathlib.Path(f).read_text())
        errors = list(v.iter_errors(cert))
        if errors:
            print(f"{f}: {errors[0].message} at {list(errors[0].absolute_path)}")
            failures += 1
        broken = copy.deepcopy(cert)
        broken["verdict"] = "probably"
        if not list(v.iter_errors(broken)):
            print(f"{f}: the schema accepts a verdict of 'probably'")
            failures += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
