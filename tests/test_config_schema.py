"""The survey schema documents every key: a description, a type, a range for numbers, a default where a key
may be left out; and the shipped configurations satisfy it."""

from pathlib import Path

import jsonschema
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((REPO / "config" / "schema.yaml").read_text(encoding="utf-8"))
KEYWORDS = {
    "$schema", "title", "description", "type", "additionalProperties", "required", "$defs", "properties",
    "propertyNames", "pattern", "default", "oneOf", "minItems", "uniqueItems", "items", "minimum", "maximum",
    "exclusiveMinimum", "exclusiveMaximum", "$ref", "enum", "minLength", "if", "then", "else", "const",
}  # fmt: skip


def _properties(node, path=""):
    """(dotted path, sub-schema, required?) of every property of the schema, through $defs, oneOf and items."""
    if not isinstance(node, dict):
        return
    required = set(node.get("required", []))
    for name, sub in node.get("properties", {}).items():
        yield f"{path}.{name}".lstrip("."), sub, name in required
        yield from _properties(sub, f"{path}.{name}")
    for key in ("oneOf",):
        for k, sub in enumerate(node.get(key, [])):
            yield from _properties(sub, f"{path}[{k}]")
    if isinstance(node.get("items"), dict):
        yield from _properties(node["items"], f"{path}[]")
    for name, sub in node.get("$defs", {}).items():
        yield from _properties(sub, f"$defs.{name}")


def _keywords(node, path=""):
    if isinstance(node, dict):
        for key, value in node.items():
            if path.endswith(("properties", "$defs")):
                yield from _keywords(value, f"{path}/{key}")
                continue
            yield path, key
            yield from _keywords(value, f"{path}/{key}")
    elif isinstance(node, list):
        for value in node:
            yield from _keywords(value, path)


def test_schema_is_a_valid_json_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)


def test_schema_uses_only_json_schema_keywords():
    # a YAML slip such as `description: spacing, km` inside a flow mapping turns `km` into a keyword
    unknown = [(path, key) for path, key in _keywords(SCHEMA) if key not in KEYWORDS]
    assert unknown == []


def test_every_key_has_a_description_type_range_and_default():
    props = list(_properties(SCHEMA))
    assert len(props) > 40
    for path, sub, required in props:
        assert "description" in sub or "$ref" in sub, f"{path}: no description"
        assert {"type", "$ref", "oneOf", "enum"} & set(sub), f"{path}: no type"
        if sub.get("type") in ("number", "integer"):
            assert {"minimum", "exclusiveMinimum"} & set(sub), f"{path}: no lower bound"
            assert {"maximum", "exclusiveMaximum"} & set(sub), f"{path}: no upper bound"
        scalar = sub.get("type") in ("number", "integer", "string", "boolean")
        if scalar and not required and not path.startswith("$defs.value") and "experiment" not in path:
            assert "default" in sub, f"{path}: optional without a default"


@pytest.mark.parametrize("name", ["config.yaml", "paper.yaml", "smoke.yaml", "table2.yaml"])
def test_shipped_configurations_satisfy_the_schema(name):
    config = yaml.safe_load((REPO / "config" / name).read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator(SCHEMA).validate(config)
