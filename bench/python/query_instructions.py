"""One munsat.Table.query call of N lookups, for callgrind (bench/python/query_instructions.sh).

    query_instructions.py TABLE N all|fv CLASSES

Gaps uniform in [-0.05, 0.95] d_rupt (none ruptured), theta = 20 deg; CLASSES = 1: r = 1.1,
u* = 20; otherwise r in [1, 1.3] and u* in [5, 50] drawn from CLASSES classes in random order.
The classes' curves are built and cached by a first call before the measured one (1 thread).
"""
import sys

import numpy as np

import munsat

table, n, mode, classes = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
t = munsat.Table(table)
rng = np.random.default_rng(1)
theta = 20.0
if classes == 1:
    r_cls, u_cls = np.array([1.1]), np.array([20.0])
else:
    r_cls, u_cls = rng.uniform(1.0, 1.3, classes), rng.uniform(5.0, 50.0, classes)
rupt = t.query(r_cls, theta, u_cls, 0.0, quantities="rupture_gap")["rupture_gap"]
t.query(r_cls, theta, u_cls, 0.0)
x = rng.uniform(-0.05, 0.95, n)
cls = rng.integers(0, classes, n)
q = None if mode == "all" else ("force", "volume")
if classes == 1:
    t.query(1.1, theta, 20.0, x * rupt[0], quantities=q, threads=1)
else:
    t.query(r_cls[cls], theta, u_cls[cls], x * rupt[cls], quantities=q, threads=1)
