# YADE side of the DEM benchmark: the same packing, FrictMat/FrictPhys/CundallStrack (linear,
# k_n = 2 E R1 R2/(R1+R2), k_s = poisson * k_n, Coulomb), NewtonIntegrator damping 0.2, periodic
# cell with velGrad = diag(-rate, rate/2, rate/2) (R = 1). Run: yade -jN -n -x yade_shear.py
# with PACKING, STEPS, WARM, DT, RATE in the environment; prints one "RESULT {json}" line.
import json, math, os, time
from yade import utils

packing = os.environ["PACKING"]
steps = int(os.environ.get("STEPS", "1000"))
warm = int(os.environ.get("WARM", "20"))
dt = float(os.environ["DT"])
rate = float(os.environ.get("RATE", "20.0"))

with open(packing) as f:
    f.readline()
    H = [float(v) for v in f.readline().split()]
    rows = [[float(v) for v in line.split()] for line in f if line.strip()]

O.periodic = True
O.cell.hSize = Matrix3(*H)
mat = O.materials.append(FrictMat(young=1e8, poisson=0.25, frictionAngle=math.radians(30.0), density=2650.0))
O.bodies.append([utils.sphere((x, y, z), r, material=mat) for x, y, z, r in rows])
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=0.2),
]
O.dt = dt
O.cell.velGrad = Matrix3(-rate, 0, 0, 0, rate / 2, 0, 0, 0, rate / 2)
O.run(warm, True)
t0 = time.time()
O.run(steps, True)
wall = time.time() - t0
nc = sum(1 for i in O.interactions if i.isReal)
s = utils.getStress()  # Love-Weber, tension positive
p = -(s[0, 0] + s[1, 1] + s[2, 2]) / 3.0
print("RESULT " + json.dumps({"code": "yade", "threads": O.numThreads, "steps": steps, "wall_s": wall,
                              "contacts": nc, "p_Pa": p, "bodies": len(O.bodies)}))
