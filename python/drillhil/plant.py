"""The plant and the SSI meter of libdrillhil: drillhil.Plant is `drillhil batch`'s plant, bit for bit."""
import ctypes
import math

from ._lib import ENERGY_FIELDS, OUTPUT_FIELDS, Diag, Energy, Handle, Outputs, lib
from .errors import ConfigError, DrillhilError


def format_value(v):
    """A configuration value as --set takes it: floats exactly (repr round-trips), bools as yes/no."""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def set_args(sets):
    """{"bit.wob": 100e3} (or a list of "K=V") as the "K=V" strings of --set, in order."""
    if sets is None:
        return []
    if isinstance(sets, dict):
        return ["%s=%s" % (k, format_value(v)) for k, v in sets.items()]
    return list(sets)


class Plant(Handle):
    """Plant(preset="seed-lab", set={...}): a plant configured as `drillhil batch --preset P --set K=V`
    configures it (a bad key or value raises ConfigError naming it). step(torque=N_m) holds a motor
    torque over one step, step(speed_rpm=R) runs the configured speed drive towards R, step() the
    configured drive.source; dt (s) defaults to sim.dt."""

    _free = "dh_plant_free"

    def __init__(self, preset="seed-lab", set=None):
        self._lib = lib()
        self.preset = preset
        self.sets = set_args(set)
        arr = (ctypes.c_char_p * max(1, len(self.sets)))(*[s.encode() for s in self.sets])
        h = ctypes.c_void_p()
        d = Diag()
        rc = self._lib.dh_plant_create(preset.encode() if preset else None, arr, len(self.sets), ctypes.byref(h),
                                       ctypes.byref(d))
        if rc < 0:
            raise ConfigError(d.text(), d.key_text(), rc)
        self._h = h
        self._y = Outputs()
        self.dt = float(self.get("sim.dt"))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def step(self, torque=None, speed_rpm=None, dt=0.0):
        """One step of dt (0: sim.dt); returns outputs()."""
        if torque is not None and speed_rpm is not None:
            raise ValueError("step: torque or speed_rpm, not both")
        if torque is not None:
            rc = self._lib.dh_plant_step(self._h, float(torque), float(dt))
        elif speed_rpm is not None:
            rc = self._lib.dh_plant_step_speed(self._h, float(speed_rpm), float(dt))
        else:
            rc = self._lib.dh_plant_step_drive(self._h, float(dt))
        if rc < 0:
            raise DrillhilError("plant step refused (%d): dt=%r for sim.dt=%r%s" % (
                rc, dt, self.dt, ", speed_rpm must be drive.speed_rpm on rgd2dof" if speed_rpm is not None else ""))
        return self.outputs()

    def outputs(self):
        """The state after the last step as a dict (SI units: t_s, omega_bit_rad_s, torque_bit_nm, stuck, ...;
        the names of `drillhil batch`'s CSV columns); hook_load_n only where a hook is modelled."""
        self._lib.dh_plant_outputs(self._h, ctypes.byref(self._y))
        out = {n: getattr(self._y, n) for n in OUTPUT_FIELDS}
        if math.isnan(out["hook_load_n"]):  # no hook (libdrillhil 1.2): absent, as from the batch CSV
            del out["hook_load_n"]
        return out

    def energy(self):
        """Energy bookkeeping [J]: stored_j, work_in_j, dissipated_j, numerical_j, axial_work_j."""
        e = Energy()
        self._lib.dh_plant_energy(self._h, ctypes.byref(e))
        return {n: getattr(e, n) for n in ENERGY_FIELDS}

    def set(self, key, value):
        """A run-time change by the emulator's rules (bit.wob, bit.friction_scale, the model's run-time plant
        keys); ConfigError names a key that cannot change or a value refused."""
        d = Diag()
        rc = self._lib.dh_plant_set(self._h, key.encode(), format_value(value).encode(), ctypes.byref(d))
        if rc < 0:
            raise ConfigError(d.text(), d.key_text() or key, rc)

    def runtime_key(self, key):
        return self._lib.dh_plant_runtime_key(self._h, key.encode()) != 0

    def get(self, key):
        """The value in force of a configuration key, as text (%.17g for numbers); ConfigError when unknown."""
        buf = ctypes.create_string_buffer(640)
        rc = self._lib.dh_plant_get(self._h, key.encode(), buf, len(buf))
        if rc < 0:
            raise ConfigError("%s: unknown key (see drillhil config)" % key, key, rc)
        return buf.value.decode()

    def schedule(self, catalog):
        """(period_s, {message name: every N periods}) of what `drillhil run` sends on this configuration."""
        n = len(catalog.messages)
        every = (ctypes.c_uint * max(1, n))()
        period = ctypes.c_double()
        d = Diag()
        rc = self._lib.dh_plant_schedule(self._h, catalog._h, ctypes.byref(period), every, n, ctypes.byref(d))
        if rc < 0:
            raise ConfigError(d.text(), d.key_text(), rc)
        return period.value, {m.name: every[i] for i, m in enumerate(catalog.messages) if every[i] > 0}


class Ssi(Handle):
    """drillhil's SSI meter: Ssi(window_s, dt_s); push(omega_bit_rad_s[, omega_top_rad_s]); value()
    (NaN: not available, until the window is full or while the top drive's mean is below 0.5 rad/s)."""

    _free = "dh_ssi_free"

    def __init__(self, window_s, dt_s):
        self._lib = lib()
        h = ctypes.c_void_p()
        d = Diag()
        rc = self._lib.dh_ssi_create(float(window_s), float(dt_s), ctypes.byref(h), ctypes.byref(d))
        if rc < 0:
            raise ConfigError(d.text(), "window", rc)
        self._h = h

    def push(self, omega_bit_rad_s, omega_top_rad_s=None):
        top = omega_bit_rad_s if omega_top_rad_s is None else omega_top_rad_s
        self._lib.dh_ssi_push_top(self._h, float(omega_bit_rad_s), float(top))

    def value(self):
        return self._lib.dh_ssi_value(self._h)

    def full(self):
        return self._lib.dh_ssi_full(self._h) != 0


def rad_s(rpm):
    return lib().dh_rad_s(float(rpm))


def rpm(rad_per_s):
    return lib().dh_rpm(float(rad_per_s))
