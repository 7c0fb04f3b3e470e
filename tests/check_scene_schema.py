#!/usr/bin/env python3
"""Checks docs/scene.schema.json with an independent validator (Python's jsonschema, Debian's
python3-jsonschema): the schema is itself a valid schema of its draft, every scene under samples/
passes it, and each planted mistake of tests/data/schema_mistakes.json fails it at the place the
mistake was planted (so a schema that rejects for some other reason does not pass).

usage: check_scene_schema.py SCHEMA SAMPLES_DIR [MISTAKES]
Exits 1 on any failure, the validator's absence included: CI installs it (scripts/setup.sh).
"""
import copy
import json
import pathlib
import sys

# JSON files under samples/ that are not scenes, with the reason. None are, today; a file listed
# here is skipped, any other .json is checked as a scene.
NOT_SCENES = {}


def fail(message):
    print("FAIL: " + message)
    return 1


def pointer_tokens(pointer):
    if pointer == "":
        return []
    if not pointer.startswith("/"):
        raise ValueError("not a JSON pointer: " + pointer)
    return [t.replace("~1", "/").replace("~0", "~") for t in pointer[1:].split("/")]


def resolve_parent(doc, pointer):
    tokens = pointer_tokens(pointer)
    node = doc
    for t in tokens[:-1]:
        node = node[int(t)] if isinstance(node, list) else node[t]
    return node, tokens[-1]


def apply_mistake(scene, case):
    scene = copy.deepcopy(scene)
    for pointer in case.get("remove", []):
        parent, key = resolve_parent(scene, pointer)
        del parent[key]
    for pointer, value in case.get("set", {}).items():
        parent, key = resolve_parent(scene, pointer)
        parent[key] = value
    return scene


def jsonschema_version():
    try:
        from importlib import metadata
        return metadata.version("jsonschema")
    except Exception:
        return "?"


def main(argv):
    if len(argv) not in (3, 4):
        print(__doc__)
        return 2
    try:
        import jsonschema
    except ImportError:
        return fail("Python's jsonschema is missing; install python3-jsonschema (scripts/setup.sh does)")

    schema_path = pathlib.Path(argv[1])
    samples = pathlib.Path(argv[2])
    mistakes_path = (pathlib.Path(argv[3]) if len(argv) == 4
                     else pathlib.Path(__file__).parent / "data" / "schema_mistakes.json")
    schema = json.loads(schema_path.read_text())
    validator_class = jsonschema.validators.validator_for(schema)
    if validator_class is not jsonschema.Draft7Validator:
        return fail("%s declares %s; expected draft-07" % (schema_path, schema.get("$schema")))
    try:
        validator_class.check_schema(schema)
    except jsonschema.exceptions.SchemaError as e:
        return fail("%s is not a valid draft-07 schema: %s" % (schema_path, e.message))
    validator = validator_class(schema)

    failures = 0
    scenes = sorted(p for p in samples.rglob("*.json")
                    if p.relative_to(samples).as_posix() not in NOT_SCENES)
    if not scenes:
        failures += fail("no scenes found under %s" % samples)
    for path in scenes:
        errors = list(validator.iter_errors(json.loads(path.read_text())))
        for e in errors:
            failures += fail("%s: %s: %s" % (path.relative_to(samples), e.json_path, e.message))
        if not errors:
            print("ok: %s passes" % path.relative_to(samples))
    for name, why in NOT_SCENES.items():
        print("skipped: %s (%s)" % (name, why))

    cases = json.loads(mistakes_path.read_text())["cases"]
    for case in cases:
        scene = apply_mistake(json.loads((samples / case["scene"]).read_text()), case)
        at = pointer_tokens(case["at"])
        errors = list(validator.iter_errors(scene))
        if not errors:
            failures += fail("%s: the schema accepts it" % case["name"])
            continue
        # An error's path is where the failing value lies; a oneOf's reasons are in its context.
        def paths(error):
            yield list(error.absolute_path)
            for sub in error.context or []:
                yield from paths(sub)
        if not any(p[:len(at)] == at for e in errors for p in paths(e)):
            failures += fail("%s: rejected, but not at %s: %s" % (
                case["name"], case["at"] or "the top level", "; ".join(
                    "%s: %s" % (e.json_path, e.message) for e in errors)))
            continue
        best = jsonschema.exceptions.best_match(errors)
        print("ok: %s is rejected (%s: %s)" % (case["name"], best.json_path, best.message))

    print("%d scenes, %d planted mistakes, %d failures (jsonschema %s)" % (
        len(scenes), len(cases), failures, jsonschema_version()))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
