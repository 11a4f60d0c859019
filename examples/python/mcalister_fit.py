"""The ONERA stall coefficients fitted to McAlister's measured NACA 0012 lift loop (frame 10022,
docs/identification.md), and the fitted loop against the measured points, saved with matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/mcalister_fit.py [OUT.png]
"""

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import stallflutter as sf  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MEASURED = ROOT / "data" / "mcalister-frame-10022-cl.csv"
# The polar of the fit in docs/identification.md: lift slope 2 pi, stall at 14 deg.
POLAR = {"aero.lift.a0_per_rad": 2 * math.pi, "aero.polar.stall_angle_deg": 14.0,
         "aero.polar.lift_deviation_slope_per_rad": 10.0}
MOTION = (12.0, 9.9, 0.098)  # alpha = 12 + 9.9 sin(phi) deg, k = 0.098


def main(out: str) -> None:
    case = sf.load_case(str(ROOT / "cases" / "stall-flutter-lco.toml"), POLAR)
    fit = sf.fit(case, str(MEASURED), motions=[(0, *MOTION)], admissible=True)
    fitted = {name: c["value"] for name, c in fit.coefficients.items()}
    print(f"{fit.termination}: " + ", ".join(f"{k} = {v:.3g}" for k, v in fitted.items()))

    loop = sf.loop(case.with_({f"aero.stall.{k}": v for k, v in fitted.items()}), *MOTION, samples=360)
    measured = [line.split(",") for line in MEASURED.read_text().splitlines()
                if line and not line.startswith("#")][1:]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    closed = [list(loop[k]) + [loop[k][0]] for k in ("alpha_deg", "cl")]  # phase 360 deg is phase 0
    ax.plot(*closed, "-", color="tab:blue", label="ONERA, fitted coefficients")
    ax.plot([float(r[0]) for r in measured], [float(r[1]) for r in measured], "o", ms=3, color="tab:red",
            label="McAlister et al. (1982), frame 10022")
    ax.set_xlabel("angle of attack (deg)")
    ax.set_ylabel("lift coefficient CL")
    ax.set_title("NACA 0012 in pitch, 12 ± 9.9 deg, k = 0.098")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "mcalister_fit.png")
