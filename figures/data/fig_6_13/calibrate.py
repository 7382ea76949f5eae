"""Issue 29.6: the calibration of dem.waves.wave_shape's threshold (CUSP_INDEX)
on synthetic surfaces of known shape (dem.waves.wave_shape_calibration: round,
1 - 2|sin| cusps and trochoids of k a = 0.5 and 0.9; n = 2-10 peaks, half
heights 1.5, 3 and 6 mm, 3 seeds; noise 1.5 mm, centre of mass random 1 mm and
period two 1 mm, drift 0.05 wavelengths a cycle, 5 % phase slips, 1 % of the
columns topped by a particle in flight; 80 cycles, 200 columns over 0.2 m)::

    python figures/data/fig_6_13/calibrate.py      # about 30 s; writes calibration.json
"""
from __future__ import annotations

import json
import math
import pathlib

import dem
from dem.studies.waves import records

HERE = pathlib.Path(__file__).resolve().parent


def main() -> None:
    df = dem.waves.wave_shape_calibration()
    groups = {}
    for (shape, sharp, expected), g in df.groupby(["shape", "sharpness", "expected"],
                                                  dropna=False):
        key = shape if not isinstance(sharp, float) or math.isnan(sharp) else f"{shape} {sharp:g}"
        groups[key] = {
            "expected": expected, "profiles": int(len(g)),
            "labels": {k: int(v) for k, v in g["label"].value_counts().items()},
            "wrong": int(((g["label"] != "none") & (g["label"] != expected)).sum()),
            "none_by_amplitude_mm": {f"{a * 1e3:g}": int(((g["amplitude"] == a)
                                                         & (g["label"] == "none")).sum())
                                     for a in sorted(set(g["amplitude"]))},
            "cusp_index_min": float(g["cusp_index"].min()),
            "cusp_index_max": float(g["cusp_index"].max()),
            "cusp_index_median": float(g["cusp_index"].median()),
            "error_median": float(g["cusp_index_error"].median()),
            "asymmetry_median": float(g["asymmetry"].median()),
            "n_right": int((g["n_found"] == g["n_peaks"]).sum())}
    out = {"threshold": dem.waves.CUSP_INDEX, "orders": list(dem.waves.SHAPE_ORDERS),
           "min_snr": dem.waves.SHAPE_SNR, "min_margin": dem.waves.SHAPE_MARGIN,
           "profiles": int(len(df)), "by_shape": groups,
           "rows": records(df)}
    (HERE / "calibration.json").write_text(json.dumps(out, indent=1, default=float) + "\n")
    for k, v in groups.items():
        print(k, v["labels"], v["wrong"], round(v["cusp_index_min"], 4),
              round(v["cusp_index_max"], 4), v["none_by_amplitude_mm"])


if __name__ == "__main__":
    main()
