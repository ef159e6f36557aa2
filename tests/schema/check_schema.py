#!/usr/bin/env python3
"""`flowcalib schema` against the files it describes: the schema is a valid draft 2020-12
schema, every shipped experiment file (experiments/, their _base_ files, models/, examples/)
validates against it with python3-jsonschema, and each of a set of broken files fails it on
the key or value that is wrong, as `flowcalib validate` fails it. Usage: SCRIPT FLOWCALIB SOURCE_DIR"""
import json
import pathlib
import subprocess
import sys
import tempfile

import jsonschema
import yaml

flowcalib, source = sys.argv[1], pathlib.Path(sys.argv[2])
schema = json.loads(subprocess.run([flowcalib, "schema"], check=True, capture_output=True, text=True).stdout)
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)


def errors(document):
    return [f"{'.'.join(map(str, e.absolute_path))}: {e.message}" for e in validator.iter_errors(document)]


found_plugins = {line.split("\t")[1] for line in subprocess.run([flowcalib, "plugins"], check=True, capture_output=True,
                                                                  text=True).stdout.splitlines()}


def plugins_named(node):
    """Every plugin a document names (`plugin:` values, and dotted `*.plugin` keys of variants)."""
    if isinstance(node, dict):
        for key, value in node.items():
            if (key == "plugin" or str(key).endswith(".plugin")) and isinstance(value, str):
                yield value
            yield from plugins_named(value)
    elif isinstance(node, list):
        for item in node:
            yield from plugins_named(item)


shipped = sorted([*source.glob("experiments/**/*.yaml"), *source.glob("models/*.yaml"), *source.glob("examples/**/*.yaml")])
checked = 0
for path in shipped:
    document = yaml.safe_load(path.read_text())
    if any(p not in found_plugins and not p.endswith(".so") for p in plugins_named(document)):
        continue  # a plugin this build has not (the python plugins without the Python module): the schema rightly refuses it
    found = errors(document)
    assert not found, f"{path.relative_to(source)} fails the schema: {found[:3]}"
    checked += 1
assert checked >= 10, f"only {checked} of {len(shipped)} shipped experiment files checked"

quickstart = yaml.safe_load((source / "experiments/quickstart.yaml").read_text())
broken = {  # each a misspelt key or a wrong value, and the word the schema's error names
    "a misspelt top-level section": ({"evaluaton": {"mode": "drive"}}, "evaluaton"),
    "a misspelt key of a core section": ({"evaluation": {"mdoe": "drive"}}, "mdoe"),
    "a value not among a key's choices": ({"evaluation": {"mode": "drives"}}, "drives"),
    "a number where a boolean goes": ({"run": {"cache": 3}}, "3"),
    "a misspelt param of the plugin named": ({"flow": {"plugin": "icp", "params": {"max_corespondence": 0.3}}}, "max_corespondence"),
    "a key of another flow plugin": ({"flow": {"plugin": "icp", "params": {"iterations": 10}}}, "iterations"),
    "a misspelt dataset key": ({"dataset": {"source": "synthetic", "train_scene": 4}}, "train_scene"),
    "an unknown plugin": ({"detector": {"plugin": "motion_geometri"}}, "motion_geometri"),
    "a misspelt dotted key in a variant": ({"variants": {"a": {"detector.params.modle": "m.fcm"}}}, "detector.params.modle"),
}
with tempfile.TemporaryDirectory() as work:
    for what, (change, word) in broken.items():
        document = {**quickstart, **change}
        found = errors(document)
        assert found, f"{what}: the schema accepts it"
        assert any(word in e for e in found), f"{what}: no error names '{word}': {found}"
        path = pathlib.Path(work) / "broken.yaml"
        path.write_text(json.dumps(document))  # JSON is YAML
        done = subprocess.run([flowcalib, "validate", str(path)], capture_output=True, text=True)
        assert done.returncode != 0, f"{what}: the schema refuses it but flowcalib validate accepts it"
print(f"check_schema: {checked} of {len(shipped)} shipped files validate (the others name plugins this build has not), {len(broken)} broken ones fail the schema and flowcalib validate")
