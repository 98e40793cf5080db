import numpy as np
from scipy.interpolate import PchipInterpolator

from parafoil_env import ParafoilParams
from parafoil_env.tables import lookup_deg


def test_lookup_is_pchip_per_level_and_linear_in_brake():
    p = ParafoilParams.paper()
    alpha = np.linspace(-25, 95, 241)
    ref = [PchipInterpolator(p.table_alpha_deg, row)(alpha) for row in p.CD_table]
    for level, ds in enumerate(p.table_delta_s):
        assert np.allclose(lookup_deg(p, alpha, ds)[1], ref[level], atol=1e-12)
    assert np.allclose(lookup_deg(p, alpha, 0.25)[1], 0.5 * (ref[0] + ref[1]), atol=1e-12)


def test_alpha_is_clamped_to_the_knots():
    p = ParafoilParams.paper()
    cl, cd, cm = lookup_deg(p, [-60.0, 150.0], 0.0)
    assert np.allclose(cl, [p.CL_table[0][0], p.CL_table[0][-1]])
    assert np.allclose(cm, [p.Cm_table[0][0], p.Cm_table[0][-1]])
