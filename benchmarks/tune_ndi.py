"""Grid over the NDI design choices within the environments' actuator (0.24 saturation,
0.24/s rate limit) on the Fig. 14 sequence; prints a Markdown table.

    python benchmarks/tune_ndi.py > docs/ndi_tuning.md
"""

import itertools
import math

from baselines.ndi import NDIVariant, run_heading
from parafoil_env import ParafoilModel, find_trim
from reports.paper import FIG14_DURATION, fig14_command, ndi_metrics


def main():
    model = ParafoilModel()
    x0 = find_trim(model, 0.0)[0].state
    print("| yaw-rate cap (deg/s) | omega_r | omega_psi | heading RMS (deg) | worst settling (s) | "
          "worst overshoot (deg) | saturated fraction |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    bandwidths = ((5.0, 2.0), (1.5, 0.6), (2.0, 0.8), (3.0, 0.8), (3.0, 1.0), (5.0, 1.0))
    for cap, (w_r, w_psi) in itertools.product((None, 12, 14, 15, 16), bandwidths):
        variant = NDIVariant("grid", 0.24, 0.24, None if cap is None else math.radians(cap), w_r, w_psi)
        m = ndi_metrics(run_heading(model, variant, x0, fig14_command, FIG14_DURATION))
        print(f"| {cap or '-'} | {w_r} | {w_psi} | {m['heading_rms_deg']:.2f} | {max(m['settling_s']):.1f} | "
              f"{max(m['overshoot_deg']):.1f} | {m['saturation_fraction']:.2f} |")


if __name__ == "__main__":
    main()
