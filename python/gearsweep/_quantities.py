"""The one table of units and names: every field of the records
(`/sweep/member`, `/gear/state`, `/run/summary`) with its CF `units` and
`long_name`, the axis keys' short names, and the library's units in CF
spelling. `to_xarray()` and `gearsweep.plot` label everything from here.

Units are UDUNITS spellings (`um`, `m s-1`, `degree`, `N`, `s`, `s-1`,
`rpm`), `1` for a dimensionless number; a field's name ends in its unit
(`_um`, `_m_per_s`, `_deg`, `_rpm`, `_n`, `_s`, `_per_second`), which
python/tests/test_xarray.py checks against this table.
"""

from typing import Dict, Optional, Tuple

#: field → (CF units, long_name).
QUANTITIES: Dict[str, Tuple[str, str]] = {
    # /sweep/member
    "index": ("1", "member index in grid order"),
    "speed_rpm": ("rpm", "gear 1 speed"),
    "ra_um": ("um", "roughness Ra of gear 1"),
    "dim": ("1", "fractal dimension D of gear 1"),
    "start_r_offset_um": ("um", "start offset of r from the static equilibrium"),
    "start_r_rate_offset": ("um", "start offset of r' from the static equilibrium, per mesh period"),
    "start_offsets": ("um", "start offset of each state component from the static equilibrium "
                            "(rates per mesh period)"),
    "axis_values": ("", "value on each axis of the grid (a word axis: the word's position)"),
    "x": ("", "swept value of a 1D sweep, else the index"),
    "lyapunov_computed": ("1", "the largest Lyapunov exponent was estimated"),
    "samples": ("1", "recorded steps analysed"),
    "surface_share": ("1", "share of recorded steps in tooth-surface contact"),
    "separation_share": ("1", "share of recorded steps with the teeth separated"),
    "back_share": ("1", "share of recorded steps in back contact"),
    "ldmf": ("1", "LDMF, largest mesh force over the static mesh force (max F_p / F_s)"),
    "dte_min_um": ("um", "smallest dynamic transmission error q"),
    "dte_max_um": ("um", "largest dynamic transmission error q"),
    "dte_pp_um": ("um", "peak-to-peak dynamic transmission error q"),
    "dte_rate_min_m_per_s": ("m s-1", "smallest DTE rate q'"),
    "dte_rate_max_m_per_s": ("m s-1", "largest DTE rate q'"),
    "alpha_min_deg": ("degree", "smallest operating pressure angle alpha"),
    "alpha_max_deg": ("degree", "largest operating pressure angle alpha"),
    "alpha_pp_deg": ("degree", "peak-to-peak operating pressure angle alpha"),
    "poincare_distinct": ("1", "distinct Poincare points"),
    "class": ("", "response class"),
    "period": ("1", "period n of a period-n response (0 otherwise)"),
    "class_code": ("1", "response class as a number (the class map's value)"),
    "lyapunov_per_cycle": ("1", "largest Lyapunov exponent per mesh period"),
    "lyapunov_per_second": ("s-1", "largest Lyapunov exponent"),
    "lyapunov_cycles": ("1", "mesh periods of the Lyapunov estimate"),
    "lyapunov_error_per_cycle": ("1", "standard error of the largest Lyapunov exponent per mesh period"),
    "lyapunov_error_per_second": ("s-1", "standard error of the largest Lyapunov exponent"),
    "lyapunov_blocks": ("1", "blocks of the Lyapunov estimate's standard error"),
    "common_x_max_um": ("um", "common mode: largest |x1 + x2|"),
    "common_y_max_um": ("um", "common mode: largest |y1 + y2|"),
    "asymmetric": ("1", "the member left the symmetric subspace"),
    "spectrum_peak_order": ("1", "strongest DTE spectrum line, in orders of the mesh frequency"),
    "spectrum_peak_um": ("um", "amplitude of the strongest DTE spectrum line"),
    "diverged": ("1", "the member diverged"),
    "diverged_cycle": ("1", "mesh cycle of divergence (0 when not diverged)"),
    "steps_per_cycle": ("1", "integration steps per mesh period"),
    "recorded_cycles": ("1", "recorded mesh cycles"),
    "poincare_q_um": ("um", "DTE q at the Poincare section (last points)"),
    "poincare_rate_m_per_s": ("m s-1", "DTE rate q' at the Poincare section (last points)"),
    "spectrum_um": ("um", "DTE spectrum amplitude"),
    # /gear/state
    "cycle": ("1", "mesh cycle"),
    "step": ("1", "step within the mesh cycle"),
    "time_s": ("s", "time"),
    "x1_um": ("um", "gear 1 displacement x1"),
    "y1_um": ("um", "gear 1 displacement y1"),
    "x2_um": ("um", "gear 2 displacement x2"),
    "y2_um": ("um", "gear 2 displacement y2"),
    "u1_um": ("um", "gear 1 rotation r_b1 (theta1 - Omega1 t)"),
    "u2_um": ("um", "gear 2 rotation r_b2 (theta2 - Omega2 t)"),
    "x1_rate_m_per_s": ("m s-1", "gear 1 velocity x1'"),
    "y1_rate_m_per_s": ("m s-1", "gear 1 velocity y1'"),
    "x2_rate_m_per_s": ("m s-1", "gear 2 velocity x2'"),
    "y2_rate_m_per_s": ("m s-1", "gear 2 velocity y2'"),
    "u1_rate_m_per_s": ("m s-1", "gear 1 rotation rate u1'"),
    "u2_rate_m_per_s": ("m s-1", "gear 2 rotation rate u2'"),
    "dte_um": ("um", "dynamic transmission error q"),
    "dte_rate_m_per_s": ("m s-1", "DTE rate q'"),
    "alpha_deg": ("degree", "operating pressure angle alpha"),
    "beta_deg": ("degree", "angle beta of the centre line"),
    "centre_distance_um": ("um", "dynamic centre distance a"),
    "backlash_half_um": ("um", "half backlash b1"),
    "mesh_force_n": ("N", "mesh force F_p"),
    "friction_force_n": ("N", "friction force F_f"),
    "mesh_state": ("1", "meshing state (+1 tooth surface, 0 separation, -1 back)"),
    # dimensions of the Dataset beyond the grid's
    "member": ("1", "member index in grid order (SweepResult.simulate(i))"),
    "order": ("1", "frequency in orders of the mesh frequency f/f_m"),
    "poincare": ("1", "Poincare point (the last kept, NaN-padded)"),
    "start": ("1", "start of the parameter point"),
    "branch": ("", "continuation branch"),
    "component": ("", "state component"),
    "point": ("1", "listed parameter point"),
    "model": ("", "model"),
    "time": ("s", "time"),
}

#: The library's units (`gearsweep config`'s keys) in CF spelling.
CF_UNITS: Dict[str, str] = {
    "": "1", "(D)": "1", "µm": "um", "µm Ra": "um", "µm/T": "um", "mm": "mm", "°": "degree",
    "kg": "kg", "kg m²": "kg m2", "N/m": "N m-1", "N s/m": "N s m-1", "N m": "N m",
    "mPa s": "mPa s", "GPa": "GPa", "rpm": "rpm",
}

#: The axis shorthands and their keys.
SHORTHANDS: Dict[str, str] = {"speed": "run.speed_rpm", "ra": "surface.ra_um", "dim": "surface.dim"}


def short_name(key: str) -> str:
    """An axis key's dimension name: `speed`, `ra`, `dim` for the three
    shorthands, else the part after the section (`mesh.ste_amplitude_um` →
    `ste_amplitude_um`, `friction.law` → `law`); each is unique among the
    keys (tested)."""
    for short, full in SHORTHANDS.items():
        if key == full:
            return short
    return key.rsplit(".", 1)[-1]


def attrs(name: str, units: Optional[str] = None, long_name: Optional[str] = None) -> Dict[str, str]:
    """`units` and `long_name` of field `name` from the table (either given
    overrides it); `units` left out for words (a class, a model)."""
    table_units, table_name = QUANTITIES.get(name, ("1", name.replace("_", " ")))
    units = table_units if units is None else units
    out = {"long_name": long_name or table_name}
    if units:
        out["units"] = units
    return out


def key_attrs(key: str, label: str, unit: str, words: bool) -> Dict[str, str]:
    """A swept key's coordinate attributes: its label without the trailing
    `(unit)`, the unit in CF spelling (none for a word axis), the key."""
    long_name = label
    if long_name.endswith(")") and " (" in long_name:
        head, tail = long_name.rsplit(" (", 1)
        if tail[:-1] in (unit, unit.split(" ")[0]) and unit:
            long_name = head
    out = {"long_name": long_name, "gearsweep_key": key}
    if not words:
        out["units"] = CF_UNITS.get(unit, unit or "1")
    return out
