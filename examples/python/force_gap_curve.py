"""Force-gap curve of a liquid bridge between equal spheres from munsat.solve, beside the closed
forms users know (Willett et al. 2000, Rabinovich et al. 2005; both for a bridge of given volume,
evaluated here with the volume munsat finds at each gap) and Lian's rupture distance.

    /usr/bin/python3 examples/python/force_gap_curve.py [out.png]

munsat's curve is at constant suction u* = u_c R/gamma (the DEM's condition); the closed forms
are regressions or approximations, not a reference: the printed ratios show how far they are.
"""
import math
import sys

import numpy as np

import munsat

r, theta_deg, ustar = 1.0, 0.0, 100.0  # equal spheres, perfect wetting, u* = 100
cos_t = math.cos(math.radians(theta_deg))

rupt = munsat.rupture(r, theta_deg, ustar)
gaps = np.linspace(0.0, rupt["rupture_gap"], 60)
b = munsat.solve(r, theta_deg, ustar, gaps)  # one call: arrays in, dict of arrays out (parallel)
F, V = b["force"], b["volume"]  # F* = F / (2 pi gamma R), V* = V / R^3, gap D* = D / R

# Willett et al. 2000, simple closed form: F* = cos(theta) / (1 + 2.1 S + 10 S^2), S = (D/2) sqrt(R/V)
S = 0.5 * gaps / np.sqrt(V)
F_willett = cos_t / (1.0 + 2.1 * S + 10.0 * S**2)
# Rabinovich et al. 2005: F* = cos(theta) / (1 + D / (2 d_sp)), d_sp = (D/2) (-1 + sqrt(1 + 2 V / (pi R D^2)))
with np.errstate(divide="ignore", invalid="ignore"):
    d_sp = 0.5 * gaps * (-1.0 + np.sqrt(1.0 + 2.0 * V / (math.pi * gaps**2)))
    F_rabinovich = np.where(gaps > 0, cos_t / (1.0 + gaps / (2.0 * d_sp)), cos_t)
# Lian et al. 1993: rupture at D = (1 + theta/2) V^(1/3) (theta in rad) for a bridge of constant
# volume, here the volume munsat finds at rupture (at constant suction the bridge ruptures sooner)
lian = (1.0 + 0.5 * math.radians(theta_deg)) * rupt["volume"] ** (1.0 / 3.0)

print(f"r = {r}, theta = {theta_deg} deg, u* = {ustar}: rupture at D* = {rupt['rupture_gap']:.5f} "
      f"(Lian {lian:.5f}), F* at contact {F[0]:.5f} (Derjaguin limit cos(theta) = {cos_t:.5f})")
print("   D*        V*         F* munsat   Willett/munsat  Rabinovich/munsat")
for k in range(0, len(gaps), 6):
    print(f"{gaps[k]:8.5f}  {V[k]:.4e}  {F[k]:.6f}    {F_willett[k] / F[k]:.4f}          {F_rabinovich[k] / F[k]:.4f}")

out = sys.argv[1] if len(sys.argv) > 1 else "force_gap_curve.png"
import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(gaps, F, "k-", label="munsat (Laplace-Young, constant u*)")
ax.plot(gaps, F_willett, "b--", label="Willett et al. 2000 (same V)")
ax.plot(gaps, F_rabinovich, "r:", label="Rabinovich et al. 2005 (same V)")
ax.axvline(lian, color="g", lw=0.8, label="Lian rupture distance (constant V = munsat V at rupture)")
ax.set_xlabel("gap D / R")
ax.set_ylabel("F / (2 pi gamma R)")
ax.set_title(f"r = {r}, theta = {theta_deg} deg, u* = {ustar}")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=120)
print("plot:", out)
