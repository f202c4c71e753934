"""A capillary table read two ways: the raw HDF5 datasets with h5py, and munsat.Table's lookup.

    /usr/bin/python3 examples/python/table_with_h5py.py [table.h5]

Default table: out/water_glass.h5 (written by scripts/main.sh). At a grid node the lookup returns
the stored bridge; between nodes it interpolates (cubic: 6-point Lagrange in theta, log u*, log r,
Hermite in s), which the last lines compare with a direct solve.
"""
import pathlib
import sys

import h5py
import numpy as np

import munsat

root = pathlib.Path(__file__).resolve().parents[2]
path = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else root / "out" / "water_glass.h5"

table = munsat.Table(path)
print(table)
print(f"material {table.material!r}, gamma {table.surface_tension_N_per_m} N/m, solver rel_tol {table.rel_tol}")

with h5py.File(path, "r") as f:
    print("root attributes:", ", ".join(sorted(f.attrs)))
    print("datasets under /bridge:", ", ".join(sorted(f["bridge"])))
    iu, it, ir = 10, 4, 0  # one curve: u*, theta, r on grid nodes
    u, th, r = (float(f["axes/ustar"][iu]), float(f["axes/theta_deg"][it]), float(f["axes/r"][ir]))
    rupt, dmin = f["curve/rupture_gap"][iu, it, ir], f["curve/min_gap"][iu, it, ir]
    s = f["axes/s"][...]
    node_gaps = rupt - (rupt - dmin) * s**2  # gap of node s_j (the schema's gap parametrisation)
    stored_force = f["bridge/force"][iu, it, ir, :]

looked_up = table.query(r, th, u, node_gaps)  # vectorised: one curve, every node gap
print(f"\ncurve u* = {u:.4g}, theta = {th} deg, r = {r}: d_rupt = {rupt:.6f}")
print("  s      gap       F* (h5py)      F* (Table.query)  rel. difference")
for j in range(0, len(s), 4):
    if looked_up["ruptured"][j]:  # s = 0 is the rupture distance itself: gap >= d_rupt means no bridge
        print(f"  {s[j]:.3f}  {node_gaps[j]:.6f}  {stored_force[j]:.10f}  (ruptured: NaN)")
        continue
    rel = abs(looked_up["force"][j] / stored_force[j] - 1.0)
    print(f"  {s[j]:.3f}  {node_gaps[j]:.6f}  {stored_force[j]:.10f}  {looked_up['force'][j]:.10f}  {rel:.1e}")

# between nodes: the lookup against the direct Laplace-Young solve
u_mid, th_mid, r_mid = u * 1.1, th + 1.0, 1.05
gaps = np.linspace(0.0, 0.9, 4) * table.query(r_mid, th_mid, u_mid, 0.0)["rupture_gap"]
lk = table.query(r_mid, th_mid, u_mid, gaps)
direct = munsat.solve(r_mid, th_mid, u_mid, gaps)
print(f"\nbetween nodes (u* = {u_mid:.4g}, theta = {th_mid} deg, r = {r_mid}): lookup / direct - 1 for F*:",
      np.array2string(lk["force"] / direct["force"] - 1.0, precision=2))
