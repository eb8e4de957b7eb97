#!/usr/bin/python3
"""Checks configs/shade-config.schema.json is a valid JSON Schema and that every
bundled example config satisfies it (the parser's own test loads them too)."""
import glob
import json
import os
import sys

import jsonschema
import yaml

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
schema = json.load(open(os.path.join(root, "configs", "shade-config.schema.json")))
jsonschema.Draft202012Validator.check_schema(schema)
failed = 0
checked = 0
for path in sorted(glob.glob(os.path.join(root, "configs", "*"))):
    if path.endswith(".schema.json") or not path.endswith((".yaml", ".yml", ".json")):
        continue
    with open(path) as f:
        data = json.load(f) if path.endswith(".json") else yaml.safe_load(f)
    errors = list(jsonschema.Draft202012Validator(schema).iter_errors(data or {}))
    checked += 1
    for e in errors:
        failed += 1
        print(f"{path}: {'/'.join(map(str, e.path))}: {e.message}")
print(f"schema: {checked} configs checked, {failed} errors")
sys.exit(1 if failed or checked < 3 else 0)
