"""drillhil.Plant is drillhil batch's plant: the same outputs, bit for bit, over 10 s (batch prints %.17g,
which float() reads back exactly)."""
import subprocess

import pytest

import drillhil
from helpers import DRILLHIL, REPO

COLUMNS = ("t_s", "phi_top_rad", "phi_bit_rad", "omega_top_rad_s", "omega_bit_rad_s", "torque_motor_nm",
           "torque_string_nm", "torque_bit_nm", "wob_n", "stuck")


def batch_csv(preset, sets, duration="10"):
    argv = [DRILLHIL, "batch", "--preset", preset, "--duration", duration, "--csv", "-"]
    for s in sets:
        argv += ["--set", s]
    return subprocess.run(argv, cwd=REPO, capture_output=True, text=True, check=True).stdout.splitlines()


def batch_rows(preset, sets):
    out = batch_csv(preset, sets)
    assert out[0] == ",".join(COLUMNS), out[0]  # the CSV's columns are the outputs' names (docs/traces.md)
    return [[float(x) for x in line.split(",")] for line in out[1:]]


@pytest.mark.parametrize("preset,sets,step", [
    ("seed-lab", [], {}),  # its sine drive, evaluated at the integrator's stages
    ("field-2dof", ["bit.wob=100000.0", "drive.source=torque", "drive.torque=9000.0"], {"torque": 9000.0}),
    ("field-2dof", ["bit.wob=100000.0", "drive.speed_rpm=60.0"], {"speed_rpm": 60.0}),
])
def test_plant_equals_batch(preset, sets, step):
    rows = batch_rows(preset, sets)
    with drillhil.Plant(preset, set=sets + ["sim.duration=10"]) as p:
        for k, row in enumerate(rows):
            y = p.step(**step)
            got = [float(y[c]) for c in COLUMNS]
            assert got == row, "step %d: Plant %r, batch %r" % (k, got, row)
        e = p.energy()
        assert e["work_in_j"] != 0.0 and set(e) >= {"stored_j", "dissipated_j"}


def test_plant_refuses_a_bad_key_or_value():
    with pytest.raises(drillhil.ConfigError) as bad_key:
        drillhil.Plant("field-2dof", set={"plant.no_such_key": 1})
    assert bad_key.value.key == "plant.no_such_key" and "plant.no_such_key" in str(bad_key.value)
    with pytest.raises(drillhil.ConfigError) as bad_value:
        drillhil.Plant("field-2dof", set={"bit.wob": -1.0})
    assert bad_value.value.key == "bit.wob"
    with pytest.raises(drillhil.ConfigError) as preset:
        drillhil.Plant("no-such-preset")
    assert "unknown preset" in str(preset.value)
    p = drillhil.Plant("field-2dof")
    with pytest.raises(drillhil.ConfigError) as not_runtime:
        p.set("plant.k", 100.0)
    assert not_runtime.value.key == "plant.k" and "cannot change during a run" in str(not_runtime.value)
    p.set("plant.mu_static", 0.9)
    assert float(p.get("plant.mu_static")) == 0.9


@pytest.mark.parametrize("preset,hooked", [("rgd-2dof", False), ("rgd-hook", True)])
def test_axial_columns_and_the_hook_only_where_modelled(preset, hooked):
    """depth_m, rop_m_h (the outputs' m/s times 3600) and, only on a hook, hook_load_n: absent elsewhere
    (not 0), from the CSV and from Plant.outputs() alike."""
    out = batch_csv(preset, [], duration="0.5")
    names = out[0].split(",")
    assert names == list(COLUMNS) + ["depth_m", "rop_m_h"] + (["hook_load_n"] if hooked else []), names
    with drillhil.Plant(preset, set=["sim.duration=0.5"]) as p:
        for k, line in enumerate(out[1:]):
            row = dict(zip(names, (float(x) for x in line.split(","))))
            y = p.step()
            assert ("hook_load_n" in y) == hooked, y
            assert row["rop_m_h"] == y["rop_m_s"] * 3600.0 and row["depth_m"] == y["depth_m"], (k, row, y)
            if hooked:
                assert row["hook_load_n"] == y["hook_load_n"] > 0.0, (k, row, y)
