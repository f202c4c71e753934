"""A suction sweep of the default wet scene: p_cap, q_cap (Eq. 5), Bishop's p (Eq. 10) and S_r
per capillary pressure u_c, collected from munsat.run's returned time series at the end of each
run (in the default scene: after its strain path, R = 1 to 2 %, which follows the wet stage).

    /usr/bin/python3 examples/python/uc_sweep.py [table.h5] [out_dir]

The scene is the embedded default (munsat.Scene()); if it has no wet stage, one is appended
(u_c imposed on the final packing, total mean stress re-equilibrated at 20 kPa). The table
(default out/water_glass.h5, written by scripts/main.sh) must cover u* = u_c R/gamma.
"""
import pathlib
import re
import sys

import munsat

root = pathlib.Path(__file__).resolve().parents[2]
table = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else root / "out" / "water_glass.h5"
out = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else root / "out" / "uc_sweep"

text = munsat.Scene().text
stage_types = re.findall(r"^type = ['\"](\w+)['\"]", text, flags=re.M)
text = text.replace("[material]\n", f'[material]\ntable = "{table}"\n', 1)  # our table
if "wet" not in stage_types:  # a dry default: wet the final packing
    text += "\n[[stage]]\ntype = \"wet\"\nu_c = 1.0e5\np = 20.0e3\n"
    stage_types.append("wet")
wet = stage_types.index("wet")
base = munsat.Scene.from_toml(text).set("output.every", 500).set("output.progress_interval", 0)

print(f"{'u_c (kPa)':>10} {'S_r (%)':>8} {'bridges':>8} {'p_cap (kPa)':>12} {'q_cap (kPa)':>12} "
      f"{'Bishop p (kPa)':>15} {'p_total (kPa)':>14}")
for u_c in (10e3, 30e3, 100e3, 300e3):
    scene = base.copy().set(f"stage.{wet}.u_c", u_c).set("output.dir", str(out / f"uc_{u_c:g}"))
    res = munsat.run(scene, progress=False)
    ts = res.timeseries
    last = -1  # the run's last row: after the strain path (the default scene wets before it), or the appended wet stage's end
    print(f"{u_c / 1e3:10.1f} {100 * ts['S_r'][last]:8.3f} {int(ts['n_bridges'][last]):8d} {ts['p_cap_Pa'][last] / 1e3:12.3f} "
          f"{ts['q_cap_Pa'][last] / 1e3:12.3f} {ts['p_bishop_Pa'][last] / 1e3:15.3f} {ts['p_total_Pa'][last] / 1e3:14.3f}")
print("time series and checkpoints:", out)
