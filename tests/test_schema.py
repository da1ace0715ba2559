"""`pegsn config`: every key listed from the schema, and the README's table generated from it."""

from pathlib import Path

from pegsn import config, schema
from pegsn.cli import main

README = Path(__file__).resolve().parents[1] / "README.md"


def test_every_key_is_listed_with_its_type_default_bound_and_a_description():
    listed = {key.name: key for key in schema.keys()}
    dumped = config.load().model_dump(mode="json")
    configured = {f"{section}.{name}" for section, values in dumped.items() for name in values}
    assert set(listed) - configured == {"tracking.overlap", "planning.ring_m"}  # the keys of the other registered methods
    assert configured <= set(listed)
    assert listed["network.p_d"].bound == ">= 0.0, <= 1.0" and listed["network.p_d"].default == "0.95"
    lifetime = listed["evaders.mean_lifetime_s"]
    assert lifetime.type == "float or unset" and lifetime.default == "unset"
    assert listed["following.obstacles"].type == "list of (float, float, float)"
    assert [name for name, key in listed.items() if not key.description and not name.endswith(".method")
            and name != "evaders.model"] == []


def test_the_readme_table_is_pegsn_config_markdown(capsys):
    assert main(["config", "--markdown"]) == 0
    assert schema.readme_table(README.read_text()) == capsys.readouterr().out, "run `make readme`"


def test_pegsn_config_prints_every_key(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "250")
    assert main(["config"]) == 0
    printed = capsys.readouterr().out
    assert "pursuers.capture_radius" in printed and "[m]" in printed  # units survive rich's markup
