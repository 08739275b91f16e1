"""Units: the SI units fpeg writes, the display units engineers read, and
values typed with units on the command line ("5kg", "1.5bar", "30mm").

Everything fpeg writes is SI (MODEL.md); plots convert at the last moment and
label the converted unit, so a number on screen always carries its unit.
"""

import math
import re

import numpy as np

from .errors import PlotError

# SI unit and long name of every name fpeg uses (include/fpeg/params.h and
# engine.h).  Only a fallback: a file's own `units`/`long_name` attributes win.
PARAMS = {
    "bore": ("m", "cylinder bore"),
    "stroke": ("m", "distance from mid-stroke to each head"),
    "clearance": ("m", "clearance length at nominal TDC"),
    "compression_ratio": ("1", "nominal compression ratio stroke/clearance"),
    "mass": ("kg", "moving mass"),
    "load": ("N s/m", "generator load force coefficient"),
    "c_visc": ("N s/m", "viscous loss coefficient"),
    "p_intake": ("Pa", "intake pressure"),
    "T_intake": ("K", "intake temperature"),
    "gamma": ("1", "ratio of heat capacities"),
    "afr": ("1", "air-fuel ratio"),
    "lhv": ("J/kg", "fuel lower heating value"),
    "eta_comb": ("1", "combustion efficiency"),
    "dp_comb": ("Pa", "constant-volume pressure rise at the clearance volume"),
    "q_comb": ("J", "heat released per firing"),
    "x0": ("m", "initial rod offset"),
    "min_clearance": ("m", "smallest allowed piston-head gap"),
    "f_drive": ("Hz", "forcing frequency of the linear model"),
}

OUTPUTS = {
    "f_n": ("Hz", "linearised natural frequency"),
    "f_air": ("Hz", "motoring (no combustion) frequency"),
    "f_d": ("Hz", "linearised damped frequency"),
    "zeta": ("1", "damping ratio"),
    "f": ("Hz", "limit-cycle frequency"),
    "x_tdc_r": ("m", "right turning point"),
    "x_tdc_l": ("m", "left turning point"),
    "amplitude": ("m", "amplitude (x_tdc_r - x_tdc_l)/2"),
    "cr_eff": ("1", "achieved compression ratio"),
    "gap": ("m", "closest approach of a piston to its head"),
    "p_max": ("Pa", "peak cylinder pressure"),
    "v_max": ("m/s", "peak rod speed"),
    "power": ("W", "electrical power"),
    "efficiency": ("1", "electrical power over fuel heat rate"),
    "cycles": ("1", "cycles simulated to convergence"),
    "t_conv": ("s", "simulated time to convergence"),
    "dp_comb": ("Pa", "constant-volume pressure rise"),
    "q_comb": ("J", "heat released per firing"),
    "T_max": ("K", "peak gas temperature"),
    "gamma_eff": ("1", "cycle-mean effective ratio of heat capacities"),
}

# Outputs that are closed forms of the inputs (MODEL.md "What a simulated
# case reports"): the same for every model, so no map of them is "model X".
CLOSED_FORM = ("f_n", "f_air", "f_d", "zeta", "dp_comb", "q_comb")

# Dimensionless quantities shown in percent.
PERCENT = {"efficiency", "eta_comb"}

# Units a user may type: unit -> (SI unit, factor, offset); SI = v * factor + offset.
_TYPED = {
    "m": ("m", 1.0, 0.0), "mm": ("m", 1e-3, 0.0), "cm": ("m", 1e-2, 0.0),
    "um": ("m", 1e-6, 0.0), "µm": ("m", 1e-6, 0.0),
    "Pa": ("Pa", 1.0, 0.0), "kPa": ("Pa", 1e3, 0.0), "MPa": ("Pa", 1e6, 0.0),
    "hPa": ("Pa", 1e2, 0.0), "bar": ("Pa", 1e5, 0.0), "mbar": ("Pa", 1e2, 0.0),
    "atm": ("Pa", 101325.0, 0.0),
    "K": ("K", 1.0, 0.0), "degC": ("K", 1.0, 273.15), "°C": ("K", 1.0, 273.15),
    "kg": ("kg", 1.0, 0.0), "g": ("kg", 1e-3, 0.0),
    "N s/m": ("N s/m", 1.0, 0.0), "Ns/m": ("N s/m", 1.0, 0.0),
    "N*s/m": ("N s/m", 1.0, 0.0), "kg/s": ("N s/m", 1.0, 0.0),
    "J": ("J", 1.0, 0.0), "kJ": ("J", 1e3, 0.0), "MJ": ("J", 1e6, 0.0),
    "J/kg": ("J/kg", 1.0, 0.0), "kJ/kg": ("J/kg", 1e3, 0.0),
    "MJ/kg": ("J/kg", 1e6, 0.0),
    "Hz": ("Hz", 1.0, 0.0), "kHz": ("Hz", 1e3, 0.0),
    "s": ("s", 1.0, 0.0), "ms": ("s", 1e-3, 0.0), "us": ("s", 1e-6, 0.0),
    "µs": ("s", 1e-6, 0.0), "min": ("s", 60.0, 0.0),
    "m/s": ("m/s", 1.0, 0.0), "mm/s": ("m/s", 1e-3, 0.0),
    "W": ("W", 1.0, 0.0), "kW": ("W", 1e3, 0.0), "MW": ("W", 1e6, 0.0),
    "%": ("1", 1e-2, 0.0), "1": ("1", 1.0, 0.0), "-": ("1", 1.0, 0.0),
}

_DIM_WORDS = {
    "m": "a length", "Pa": "a pressure", "K": "a temperature", "kg": "a mass",
    "N s/m": "a damping coefficient", "J": "an energy",
    "J/kg": "a specific energy", "Hz": "a frequency", "s": "a time",
    "m/s": "a velocity", "W": "a power", "1": "dimensionless",
}

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def normalise_unit(text):
    """Canonical spelling of a unit string as it may appear in a file."""
    if text is None:
        return None
    u = " ".join(str(text).replace("·", " ").replace("*", " ").split())
    if u in ("", "-", "1", "none", "None", "dimensionless"):
        return "1"
    return {"Ns/m": "N s/m", "N.s/m": "N s/m", "kg s-1": "N s/m"}.get(u, u)


def lookup_typed(unit):
    """(SI unit, factor, offset) for a unit a person typed, or None."""
    u = " ".join(unit.replace("·", " ").split())
    if u in _TYPED:
        return _TYPED[u]
    squeezed = u.replace(" ", "")
    for key, val in _TYPED.items():
        if key.replace(" ", "") == squeezed:
            return val
    return None


def dim_word(si_unit):
    return _DIM_WORDS.get(si_unit, "in '%s'" % si_unit)


def parse_value(text, si_unit, what, quantity="the quantity"):
    """SI value of `text` ("5kg", "1.5 bar", "30mm", "0.035") for `quantity`,
    which is in `si_unit`.  A bare number is SI.  `what` prefixes messages."""
    m = _NUMBER.match(text)
    if not m:
        raise PlotError("%s: '%s' is not a number (with an optional unit, e.g. "
                        "'5kg', '1.5bar', '30mm')" % (what, text))
    value = float(m.group(1))
    unit = m.group(2)
    if not unit:
        return value
    spec = lookup_typed(unit)
    if spec is None:
        raise PlotError("%s: unknown unit '%s' in '%s'" % (what, unit, text))
    target = normalise_unit(si_unit) if si_unit else None
    if target is not None and spec[0] != target:
        raise PlotError("%s: unit '%s' is %s, but %s is in %s"
                        % (what, unit, dim_word(spec[0]), quantity, target))
    return value * spec[1] + spec[2]


def column_unit_factor(unit, what):
    """(SI unit, factor, offset) for a CSV column's bracketed unit."""
    spec = lookup_typed(unit)
    if spec is None:
        raise PlotError("%s: unknown unit '%s'" % (what, unit))
    return spec


class Display:
    """How one quantity is shown: unit label and the map from SI values."""

    def __init__(self, unit, factor=1.0, offset=0.0):
        self.unit = unit
        self.factor = factor
        self.offset = offset

    def __call__(self, si):
        return np.asarray(si, dtype=float) * self.factor + self.offset

    def scalar(self, si):
        return float(si) * self.factor + self.offset

    def fmt(self, si, digits=4):
        """'1.5 bar', '35 mm', '12 %'."""
        v = self.scalar(si)
        if not math.isfinite(v):
            return "nan"
        text = "%.*g" % (digits, v)
        return text if self.unit in ("-", "") else "%s %s" % (text, self.unit)


def display_for(si_unit, name=None, values=None):
    """The display unit for a quantity in `si_unit`: bar for pressures, mm for
    lengths, kW for powers of 1 kW and above, % for efficiencies."""
    u = normalise_unit(si_unit) if si_unit is not None else None
    big = None
    if values is not None:
        arr = np.asarray(values, dtype=float)
        arr = arr[np.isfinite(arr)]
        big = float(np.max(np.abs(arr))) if arr.size else None
    if u == "Pa":
        return Display("bar", 1e-5)
    if u == "m":
        return Display("mm", 1e3)
    if u == "W":
        if big is not None and big >= 1000.0:
            return Display("kW", 1e-3)
        return Display("W")
    if u == "J/kg":
        return Display("MJ/kg", 1e-6)
    if u == "1" or u is None:
        if name in PERCENT:
            return Display("%", 100.0)
        return Display("-")
    return Display(u)


def known_unit(name):
    """SI unit of a known fpeg name, or None."""
    if name in OUTPUTS:
        return OUTPUTS[name][0]
    if name in PARAMS:
        return PARAMS[name][0]
    if name.startswith("constraint_"):
        return known_unit(name[len("constraint_"):])
    return None


def known_long_name(name):
    if name in OUTPUTS:
        return OUTPUTS[name][1]
    if name in PARAMS:
        return PARAMS[name][1]
    return None


def label(long_name, display):
    """'long_name [unit]' ('[-]' for dimensionless)."""
    return "%s [%s]" % (long_name, display.unit or "-")
