"""Material table: defaults, [materials] overrides, [parts.*.materials] by name, bad names."""
from pathlib import Path

import pytest

from export.cli import main
from export.parts.config import PICKER_MATERIALS, PLANTER_MATERIALS, parts_and_check
from geargen.config import Table, load_toml
from geargen.errors import ConfigError
from geargen.materials import DEFAULT_MATERIALS, lookup, material_table

SEED = Path(__file__).resolve().parent.parent / "export" / "examples" / "seed.toml"


def test_defaults_are_physical_and_every_default_part_material_exists():
    for m in DEFAULT_MATERIALS.values():
        assert 900 < m.density < 8000 and 0 < m.nu < 0.5 and m.E > 1000
        if m.gear_rated:
            # an endurance limit below the contact limit and below yield x 2 (ISO 6336-5 range)
            assert 0 < m.sigma_Flim < m.sigma_Hlim and m.sigma_Flim < 2 * m.yield_strength
    steel = DEFAULT_MATERIALS["steel C45 normalised"]
    assert (steel.density, steel.E, steel.nu) == (7850.0, 210000.0, 0.30)
    for name in list(PLANTER_MATERIALS.values()) + list(PICKER_MATERIALS.values()):
        assert name in DEFAULT_MATERIALS
    for role in ("sun", "idler", "planet"):
        assert DEFAULT_MATERIALS[PLANTER_MATERIALS[role]].gear_rated


def test_override_and_new_material():
    lib = material_table(Table({"steel C45 normalised": {"sigma_Flim": 200.0},
                                "bronze CuSn12": {"density": 8700, "yield": 150, "E": 100000,
                                                  "sigma_Flim": 120, "sigma_Hlim": 400}},
                               "materials"))
    assert lib["steel C45 normalised"].sigma_Flim == 200.0
    assert lib["steel C45 normalised"].sigma_Hlim == 470.0          # untouched values kept
    b = lib["bronze CuSn12"]
    assert (b.density, b.nu, b.gear_rated) == (8700.0, 0.3, True)
    with pytest.raises(ConfigError) as exc:
        material_table(Table({"new": {"density": 1000}}, "materials"))
    assert exc.value.key == "materials.new.yield"
    with pytest.raises(ConfigError) as exc:
        material_table(Table({"PA66": {"nu": 0.7}}, "materials"))
    assert exc.value.key == "materials.PA66.nu"


def test_parts_take_materials_by_name():
    config = load_toml(SEED)
    config["parts"]["planter"]["materials"] = {"sun": "steel 42CrMo4 QT"}
    config["parts"]["picker"]["materials"] = {"block": "PA66"}
    parts, _ = parts_and_check(config)
    assert parts.planter.material("sun") == "steel 42CrMo4 QT"
    assert parts.planter.material("idler") == PLANTER_MATERIALS["idler"]
    assert parts.picker.material("block") == "PA66"


def test_unknown_material_names_it_and_the_table():
    config = load_toml(SEED)
    config["parts"]["planter"]["materials"] = {"arm": "unobtainium"}
    with pytest.raises(ConfigError) as exc:
        parts_and_check(config)
    text = str(exc.value)
    assert exc.value.key == "parts.planter.materials.arm" and "'unobtainium'" in text
    assert '"aluminium 6061-T6"' in text and "\n" not in text
    with pytest.raises(ConfigError):
        lookup(DEFAULT_MATERIALS, 3, "x")


def test_unknown_material_on_the_command_line_exits_2(tmp_path, capsys):
    text = SEED.read_text().replace("[parts.picker]\n", '[parts.picker]\nmaterials = {claws = "wood"}\n')
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    out = tmp_path / "out"
    assert main(["parts", str(cfg), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "parts.picker.materials.claws" in err and "wood" in err
    assert not out.exists()


@pytest.mark.parametrize("machine", [True, False])
def test_an_unrated_gear_material_is_refused_when_the_config_is_read(machine):
    """Issue 28: ``sun = "steel S235"`` (no sigma_Flim / sigma_Hlim) is refused by the
    validator, before any stage, whether or not [machine] asks for the gear rating."""
    from export.config import build_config
    from export.pipeline.examples import example_text
    from geargen.config import parse_toml
    from geargen.errors import ConfigError
    data = parse_toml(example_text("seed"), source="seed")
    if not machine:
        del data["machine"]
    data.setdefault("parts", {}).setdefault("planter", {})["materials"] = {"sun": "steel S235"}
    with pytest.raises(ConfigError) as exc:
        build_config(data)
    assert exc.value.key == "parts.planter.materials.sun" and "rated for gears" in str(exc.value)
