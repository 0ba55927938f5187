"""Exit 1, listing them, if a JSON file holds reals with float noise: a real
that is not its own shortest 15-digit form (0.1 + 0.2, not 0.3).
Usage: float_noise.py FILE"""
import json
import sys


def reals(j):
    if isinstance(j, float):
        yield j
    elif isinstance(j, dict):
        for v in j.values():
            yield from reals(v)
    elif isinstance(j, list):
        for v in j:
            yield from reals(v)


with open(sys.argv[1], encoding="utf-8") as f:
    noisy = [x for x in reals(json.load(f)) if float("%.15g" % x) != x]
if noisy:
    print("reals with float noise:", noisy[:10])
    sys.exit(1)
