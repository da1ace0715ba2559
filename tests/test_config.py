"""The scenario schema: the paper's defaults, overrides, and one-line errors."""

import typing

import pytest

from pegsn import config
from pegsn.errors import PegsnError


def test_defaults_are_the_papers_section_viii():
    cfg = config.load()
    net = cfg.network
    assert (cfg.region.width, cfg.region.height) == (100.0, 100.0)
    assert (net.n_nodes, net.r_t, net.r_s, net.alpha, net.gamma) == (400, 20.0, 5.0, 2.0, 1.0)
    assert net.beta_value == pytest.approx(2 * (1 + 1 * 5.0**2))
    assert (net.p_te, net.p_de, net.p_d, net.false_alarm_rate) == (0.05, 0.05, 0.95, 1.0)
    assert cfg.tracking.accel_noise_std == 0.15
    assert cfg.r_std**2 == pytest.approx(5.0**2 / 16)
    assert (cfg.evaders.count, cfg.pursuers.count) == (5, 5)


def test_overrides_are_typed_from_toml():
    cfg = config.load(overrides=["network.p_d=0.9", "assignment.method=greedy", "sim.seed=7"])
    assert cfg.network.p_d == 0.9 and cfg.assignment.method == "greedy" and cfg.sim.seed == 7
    assert config.load(seed=11).sim.seed == 11


def test_toml_roundtrip(tmp_path):
    cfg = config.load(overrides=["evaders.count=3", "network.beta=40"])
    path = tmp_path / "c.toml"
    path.write_text(cfg.to_toml())
    again = config.load(path)
    assert again == cfg and again.digest() == cfg.digest()


@pytest.mark.parametrize(
    "override, field",
    [
        ("network.p_d=1.5", "network.p_d"),
        ("network.p_te=-0.1", "network.p_te"),
        ("network.bogus=1", "network.bogus"),
        ("sim.dt_s=fast", "sim.dt_s"),
        ("network.r_t=9", "network.r_t"),
        ("assignment.method=magic", "assignment.method"),
        ("sim.scan_period_s=0.25", "sim.scan_period_s"),
        ("nosuch.key=1", "nosuch"),
        ("sim.duration_s=inf", "sim.duration_s"),
        ("network.eta=nan", "network.eta"),
        ("network.eta=0", "network.eta"),
    ],
)
def test_bad_values_name_their_field_in_one_line(override, field):
    with pytest.raises(PegsnError) as caught:
        config.load(overrides=[override])
    message = str(caught.value)
    assert message.startswith(field) and "\n" not in message


def test_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(PegsnError, match="cannot read"):
        config.load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[sim\nseed = 1")
    with pytest.raises(PegsnError, match="not valid TOML"):
        config.load(bad)


def test_malformed_override():
    with pytest.raises(PegsnError, match="section.key=value"):
        config.load(overrides=["network.p_d"])
    with pytest.raises(PegsnError, match="must be section.key"):
        config.load(overrides=["p_d=0.3"])


# ----------------------------------------------------------------------------- strict types, bounds, fit, cost


@pytest.mark.parametrize("override, field", [
    ("evaders.count=true", "evaders.count"),
    ('pursuers.count="5"', "pursuers.count"),
    ("pursuers.count=5.0", "pursuers.count"),
    ('sim.duration_s="20"', "sim.duration_s"),
    ("sim.duration_s=false", "sim.duration_s"),
    ("network.deployment=1", "network.deployment"),
])
def test_no_bool_or_string_is_coerced_to_a_number_in_set_and_toml_alike(tmp_path, override, field):
    with pytest.raises(PegsnError, match=rf"^{field}: "):
        config.load(overrides=[override])
    section, rest = override.split(".", 1)
    key, value = rest.split("=", 1)
    path = tmp_path / "c.toml"
    path.write_text(f"[{section}]\n{key} = {value}\n")
    with pytest.raises(PegsnError, match=rf"^{field}: "):
        config.load(path)


def test_integers_are_taken_for_floats_and_obstacle_arrays_for_triples():
    cfg = config.load(overrides=["sim.duration_s=20", "following.obstacles=[[10, 10, 2]]"])
    assert cfg.sim.duration_s == 20.0 and cfg.following.obstacles == [(10, 10, 2)]


def _numeric_fields():
    """Every numeric key of every section, the keys of each method's own model included."""
    for section in config.Config.model_fields:
        fields = {name: field for model in config.section_models(section) for name, field in model.model_fields.items()}
        for name, field in fields.items():
            if {int, float} & {field.annotation, *typing.get_args(field.annotation)}:
                yield f"{section}.{name}", field


def test_every_number_in_the_schema_has_a_finite_documented_upper_bound():
    """Introspects the schema (what `pegsn config` lists): a new field without a bound fails here."""
    unbounded = [key for key, field in _numeric_fields()
                 if not any(getattr(m, "le", None) is not None or getattr(m, "lt", None) is not None
                            for m in field.metadata)]
    assert unbounded == []
    assert len(list(_numeric_fields())) > 80


@pytest.mark.parametrize("override, field", [
    ("sim.duration_s=1e308", "sim.duration_s"), ("region.width=1e308", "region.width"),
    ("pursuers.u_max=1e308", "pursuers.u_max"), ("sim.dt_s=1e-300", "sim.dt_s"),
    ("sim.seed=18446744073709551615", "sim.seed"), ("pursuers.count=10000", "pursuers.count"),
    ("network.n_nodes=10000000", "network.n_nodes"), ("following.obstacles=[[1e300, 0, 1]]", "following.obstacles"),
])
def test_sizes_and_durations_beyond_their_bounds_are_refused(override, field):
    with pytest.raises(PegsnError, match=rf"^{field}: ") as caught:
        config.load(overrides=[override])
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize("overrides, field", [
    (["region.width=3", "region.height=3"], "region.width"),  # smaller than a capture disc
    (["region.height=20"], "evaders.margin"),  # 15 m margin on both sides of 20 m
    (["pursuers.count=200"], "pursuers.count"),  # 0.5 m apart on the 100 m edge, epsilon = 1
    (["pursuers.count=11", "pursuers.safe_distance=10"], "pursuers.count"),
    (["pursuers.start=uniform", "pursuers.count=122", "pursuers.safe_distance=10"], "pursuers.count"),
])
def test_the_region_must_hold_a_capture_disc_the_evader_margin_and_the_pursuers_starts(overrides, field):
    with pytest.raises(PegsnError, match=rf"^{field}: "):
        config.load(overrides=overrides)


def test_the_largest_scenarios_that_fit_are_accepted():
    config.load(overrides=["pursuers.count=100"])  # exactly epsilon apart on the edge
    config.load(overrides=["pursuers.start=uniform", "pursuers.count=121", "pursuers.safe_distance=10"])
    config.load(overrides=["region.height=31", "evaders.count=0", "evaders.margin=100"])


def test_a_game_above_the_memory_or_work_cap_is_refused_unless_forced():
    big_network = ["network.n_nodes=1000000"]
    with pytest.raises(PegsnError, match=r"^network\.n_nodes: .*GiB of memory.*--force"):
        config.load(overrides=big_network)
    assert config.load(overrides=big_network, force=True).network.n_nodes == 1_000_000
    many = ["pursuers.count=1000", "region.width=1000", "region.height=1000", "sim.duration_s=1000"]
    with pytest.raises(PegsnError, match=r"^pursuers\.count: .*units of work.*--force"):
        config.load(overrides=many)
    # 200 pursuers in a 320 m square (the planner's frozen paths indexed) and the README's 50 v 50 game
    # stay under the caps
    config.load(overrides=["pursuers.count=200", "region.width=320", "region.height=320"])
    config.load(overrides=["evaders.count=50", "pursuers.count=50", "region.width=320", "region.height=320",
                           "network.n_nodes=4096", "network.n_supernodes=16", "sim.duration_s=250"])


@pytest.mark.parametrize("n, side", [(400, 100), (3600, 100), (10000, 400)])
def test_the_network_memory_estimate_bounds_the_measured_peak_within_2x(n, side):
    import tracemalloc

    import numpy as np

    from pegsn.network import SensorNetwork

    cfg = config.load(overrides=[f"network.n_nodes={n}", f"region.width={side}", f"region.height={side}"])
    tracemalloc.start()
    try:
        SensorNetwork.from_config(cfg, np.random.default_rng(0))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak <= config.estimate(cfg).memory["network.n_nodes"] <= 2 * peak


def test_config_toml_records_every_key_and_round_trips_to_an_identical_config():
    import tomllib

    from pegsn import schema

    original = config.load(overrides=["evaders.mean_lifetime_s=80", "following.obstacles=[[50.0, 50.0, 5.0]]"],
                           seed=7)
    text = original.to_toml()
    assert config.build(tomllib.loads(text), []) == original
    for key in schema.keys():  # set keys as assignments, unset ones (None) as commented lines
        section, name = key.name.rsplit(".", 1)
        if name not in type(getattr(original, section)).model_fields:
            continue  # a key of another method of the layer (schema.keys lists every registered method's)
        assert f"\n{name} = " in text or f"\n# {name} = " in text, key.name
    assert "# thrust_max = ..." in text and "\nmean_lifetime_s = 80" in text


def test_an_unknown_key_names_the_nearest_valid_ones():
    with pytest.raises(PegsnError, match=r"tracking\.mehod: unknown key; did you mean tracking\.method\?"):
        config.load(overrides=["tracking.mehod=gnn"])
    with pytest.raises(PegsnError, match=r"the keys of sim are seed, duration_s"):
        config.load(overrides=["sim.xyzzy=1"])


def test_an_unset_tracker_is_the_hierarchical_chain_from_the_measured_node_count_on(tmp_path):
    """``tracking.method`` unset: ``mcmcda`` below ``HIERARCHICAL_FROM_NODES`` nodes, ``mcmcda-hierarchical``
    from it on (its own keys then taken too); a method set by name is kept at any size, and the choice
    survives a TOML round trip. Fails against a threshold off by one node either way."""
    limit = config.HIERARCHICAL_FROM_NODES
    assert config.load(overrides=[f"network.n_nodes={limit - 1}"]).tracking.method == "mcmcda"
    chosen = config.load(overrides=[f"network.n_nodes={limit}"], force=True)
    assert chosen.tracking.method == "mcmcda-hierarchical" and chosen.tracking.overlap == 10.0
    assert config.load(overrides=[f"network.n_nodes={limit}", "tracking.method=mcmcda"], force=True).tracking.method == "mcmcda"
    assert config.load(overrides=[f"network.n_nodes={limit}", "tracking.gate=9"], force=True).tracking.method == \
        "mcmcda-hierarchical"
    assert config.load().tracking.method == "mcmcda"
    path = tmp_path / "big.toml"
    path.write_text(chosen.to_toml())
    assert config.load(path, force=True) == chosen
