import json
import math
from importlib import resources

import numpy as np
import pytest

from parafoil_env import ParafoilParams
from parafoil_env.params import apparent_mass_eq15, box_inertia


def _reference():
    return json.loads(resources.files("parafoil_env").joinpath("data/reference_parameters.json").read_text())


def test_paper_set_is_the_reference_json():
    ref, p = _reference(), ParafoilParams.paper()
    assert p.payload_mass == 135.0 and p.canopy_mass == 5.0
    assert p.line_length == -7.5 and p.rigging_deg == pytest.approx(9.0)
    assert p.line_drag_coefficient == pytest.approx(40 * 7.5 * 0.0035 / 28.0)
    assert np.allclose(p.CL_table, ref["longitudinal_tables"]["CL"])
    assert ParafoilParams.paper(rigging_deg=6.0).rigging_rad == pytest.approx(math.radians(6.0))


def test_eq15_reproduces_the_apparent_mass_and_inertia():
    ref = _reference()["mass"]
    masses, inertias = apparent_mass_eq15(1.225, 3.75, 7.5, 0.675)
    assert np.allclose(masses, ref["apparent_mass_ABC"], rtol=1e-12)
    assert np.allclose(inertias, ref["apparent_inertia_IA_IB_IC"], rtol=1e-12)
    assert ref["included_air_mass"] == pytest.approx(1.225 * 7.5 * 3.75 * 0.675 / 2)
    assert np.allclose(box_inertia(5.0, 3.75, 7.5, 0.675), ref["canopy_rigid_inertia_diag"])


@pytest.mark.parametrize("field, value", [
    ("payload_mass", 0.0), ("canopy_mass", -1.0), ("span", -7.5), ("canopy_area", 0.0),
    ("rho", float("nan")), ("line_length", 7.5), ("payload_inertia", (11.0, 0.0, 11.0)),
    ("apparent_mass", (1.0, 2.0)), ("CY_beta", float("inf")),
])
def test_non_physical_values_raise_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        ParafoilParams.paper().replace(**{field: value})


def test_tables_need_increasing_alpha():
    p = ParafoilParams.paper()
    alpha = list(p.table_alpha_deg)
    alpha[3], alpha[4] = alpha[4], alpha[3]
    with pytest.raises(ValueError, match="table_alpha_deg"):
        p.replace(table_alpha_deg=tuple(alpha))
    with pytest.raises(ValueError, match="CD_table"):
        p.replace(CD_table=p.CD_table[:2])
