# YADE side of the wet DEM benchmark: the DEM benchmark packing and shear of bench/dem/yade_shear.py
# (same FrictMat, linear CundallStrack, damping 0.2, Cell.velGrad for R = 1, same dt) with capillary
# bridges from Law2_ScGeom_CapillaryPhys_Capillarity reading the files of `munsat-tablegen export-yade`.
# Bridges form at contact (createDistantMeniscii = False) and live until YADE's interpolated rupture
# distance; the packing is dense, so every contact carries a bridge from the first step.
# Run: yade -jN -n -x yade_wet_shear.py with PACKING, STEPS, WARM, DT, RATE, CAPDIR (directory holding
# M(r=1) ... M(r=10)), UC (capillary pressure, Pa), GAMMA (N/m) in the environment; prints one
# "RESULT {json}" line. DRY=1 runs the same script without the capillary engine (a check that the
# scene equals bench/dem/yade_shear.py's).
import json, math, os, time
from yade import utils

packing = os.path.abspath(os.environ["PACKING"])
steps = int(os.environ.get("STEPS", "1000"))
warm = int(os.environ.get("WARM", "20"))
dt = float(os.environ["DT"])
rate = float(os.environ.get("RATE", "20.0"))
capdir = os.path.abspath(os.environ.get("CAPDIR", "."))
uc = float(os.environ.get("UC", "116800"))
gamma = float(os.environ.get("GAMMA", "0.073"))
dry = os.environ.get("DRY", "0") == "1"
factor = float(os.environ.get("DETECTION_FACTOR", "1.05"))  # > 1 + D_rupt/(R1+R2) (~1.03 at u* = 20)

with open(packing) as f:
    f.readline()
    H = [float(v) for v in f.readline().split()]
    rows = [[float(v) for v in line.split()] for line in f if line.strip()]

os.chdir(capdir)  # the capillary law opens M(r=X) in the working directory when it is constructed
O.periodic = True
O.cell.hSize = Matrix3(*H)
mat = O.materials.append(FrictMat(young=1e8, poisson=0.25, frictionAngle=math.radians(30.0), density=2650.0))
O.bodies.append([utils.sphere((x, y, z), r, material=mat) for x, y, z, r in rows])
if dry:
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack()]),
        NewtonIntegrator(damping=0.2),
    ]
else:
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=factor)]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=factor)],
                        [Ip2_FrictMat_FrictMat_CapillaryPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack(neverErase=True)]),
        Law2_ScGeom_CapillaryPhys_Capillarity(capillaryPressure=uc, surfaceTension=gamma, label="cap"),
        NewtonIntegrator(damping=0.2),
    ]
O.dt = dt
O.cell.velGrad = Matrix3(-rate, 0, 0, 0, rate / 2, 0, 0, 0, rate / 2)
O.run(warm, True)
bridges0 = 0 if dry else sum(1 for i in O.interactions if i.isReal and i.phys.meniscus)
t0 = time.time()
O.run(steps, True)
wall = time.time() - t0
nc = sum(1 for i in O.interactions if i.isReal and i.geom.penetrationDepth > 0)
bridges = 0 if dry else sum(1 for i in O.interactions if i.isReal and i.phys.meniscus)
vol = 0.0 if dry else sum(i.phys.vMeniscus for i in O.interactions if i.isReal and i.phys.meniscus)
fcap = 0.0 if dry else sum(i.phys.fCap.norm() for i in O.interactions if i.isReal and i.phys.meniscus)
s = utils.getStress()  # contact (Love-Weber) part only, tension positive
p = -(s[0, 0] + s[1, 1] + s[2, 2]) / 3.0
print("RESULT " + json.dumps({"code": "yade", "threads": O.numThreads, "steps": steps, "wall_s": wall,
                              "contacts": nc, "bridges_start": bridges0, "bridges": bridges, "water_volume": vol,
                              "mean_fcap": fcap / max(bridges, 1), "p_Pa": p, "bodies": len(O.bodies),
                              "wet": not dry}))
