"""The bifurcation diagram of the report's wing: the HB-N limit-cycle branch against airspeed
(stable solid, unstable dashed) and the time-domain runs as dots, saved with matplotlib. Past
the branch's loss of stability (about 16.2 m/s) the runs diverge and are not drawn.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/bifurcation_diagram.py [OUT.png]
"""
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import stallflutter as sf

case = sf.load_case(str(Path(__file__).resolve().parents[2] / "cases" / "stall-flutter-lco.toml"))
rows = sf.sweep(case, (8, 20, 25), method="both").columns   # one numpy array per JSON key
hb, td = rows["method"] == "hb", rows["method"] == "td"
stable = np.array([s is True for s in rows["stable"]])
for flag, style in ((True, "-"), (False, "--")):            # the branch in its order, through folds
    plt.plot(rows["speed_m_s"][hb], np.where(stable[hb] == flag, rows["alpha_amplitude_deg"][hb], np.nan), style,
             color="tab:blue", label=f"HB-N branch, {'stable' if flag else 'unstable'}")
for outcome, marker in (("limit_cycle", "o"), ("decayed", "x")):  # a decayed run: amplitude 0
    runs = td & (rows["outcome"] == outcome)
    plt.plot(rows["speed_m_s"][runs], np.nan_to_num(rows["alpha_amplitude_deg"][runs]), marker, color="tab:red",
             label=f"time domain: {outcome.replace('_', ' ')}")
plt.xlabel("airspeed U (m/s)")
plt.ylabel("angle-of-attack amplitude (deg)")
plt.title("Stall-flutter limit cycles of the report's wing")
plt.legend()
plt.grid(alpha=0.3)
plt.savefig(sys.argv[1] if len(sys.argv) > 1 else "bifurcation_diagram.png", dpi=120)
