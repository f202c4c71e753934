# What YADE's utils.avgNumInteractions counts in a dry and in a wet (capillary) periodic packing.
#
#   cd DIR && PACKING=pack.txt yade -n -x /path/to/bench/yade/coordination.py
#
# DIR must hold the ten capillary files M(r=1) ... M(r=10) that Law2_ScGeom_CapillaryPhys_Capillarity
# reads from the working directory (`munsat-tablegen export-yade --theta 0 --out-dir DIR`, see
# bench/results/yade_coordination.md). PACKING is a packing in munsat-run's --export-packing format
# (a periodic cell already at P). Other parameters from the environment (defaults in brackets):
# KAPPA [1e4] = k_n/(p d) = E/(2 p) sets E (use the packing's own); P [20.6e3] Pa, the packing's
# pressure (for E only: the cell stays fixed, YADE's PeriTriaxController let this packing relax
# to a fifth of P within 20,000 steps, and the counts do not need a servo); F [1.2] the interactionDetectionFactor
# = aabbEnlargeFactor of the capillary set-up (YADE's
# examples/capillaryLaplaceYoung/triaxCapillarityDelaunay.py uses 1.2); UC [125e3] Pa suction;
# MAXSTEPS [10000] steps per phase; OUT [.] where the packings and coordination.json go.
#
# Phases: (1) dry, the plain set-up (factor 1, CundallStrack erasing separated pairs), friction
# 30 deg, MAXSTEPS steps in the fixed cell. Count. (2) the capillary set-up: factor F,
# CundallStrack(neverErase=True) (CapillaryPhys throughout), 10 steps with the capillary law dead,
# count; the law alive at UC, count after 10 steps and after MAXSTEPS.
# (3) createDistantMeniscii=True for one step (YADE's drying-path option); count, MAXSTEPS, count.
# Each count: countReal, avgNumInteractions() and (skipFree=True), touching pairs, pairs with a
# meniscus at contact / at a gap, real pairs at a gap without meniscus; the positions are written
# in the same format for bench/yade/count_rules.py.
import json
import math
import os
import random

from yade import pack, utils

N = int(os.environ.get("N", "400"))
KAPPA = float(os.environ.get("KAPPA", "1e4"))
P = float(os.environ.get("P", "20.6e3"))
F = float(os.environ.get("F", "1.2"))
UC = float(os.environ.get("UC", "125e3"))
PACKING = os.environ["PACKING"]
MAXSTEPS = int(os.environ.get("MAXSTEPS", "10000"))
OUT = os.environ.get("OUT", ".")
E = 2.0 * KAPPA * P  # k_n = 2 E R1 R2/(R1 + R2) = E R for equal spheres, kappa = E R/(p 2R)

O.periodic = True
with open(PACKING) as f:
    f.readline()
    O.cell.hSize = Matrix3(*[float(v) for v in f.readline().split()])
    rows = [[float(v) for v in line.split()] for line in f if line.strip()]
mat = O.materials.append(FrictMat(young=E, poisson=0.25, frictionAngle=math.radians(30.0), density=2650.0))
O.bodies.append([utils.sphere((x, y, z), r, material=mat) for x, y, z, r in rows])
N = len(O.bodies)

bo1 = Bo1_Sphere_Aabb(aabbEnlargeFactor=1.0)
collider = InsertionSortCollider([bo1])
ig2 = Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=1.0)
law = Law2_ScGeom_FrictPhys_CundallStrack(neverErase=False)
cap = Law2_ScGeom_CapillaryPhys_Capillarity(capillaryPressure=0.0, surfaceTension=0.073, dead=True)
newton = NewtonIntegrator(damping=0.8)
O.engines = [ForceResetter(), collider,
             InteractionLoop([ig2], [Ip2_FrictMat_FrictMat_CapillaryPhys()], [law]),
             cap, newton]
O.dt = 0.5 * utils.PWaveTimeStep()
def porosity():
    return 1.0 - sum(4.0 / 3.0 * math.pi * b.shape.radius ** 3 for b in O.bodies) / O.cell.volume


def count(label):
    real = [i for i in O.interactions if i.isReal]
    touching = [i for i in real if i.geom.penetrationDepth > 0]
    men = [i for i in real if i.phys.meniscus]
    men_gap = [i for i in men if i.geom.penetrationDepth <= 0]
    dry_gap = [i for i in real if i.geom.penetrationDepth <= 0 and not i.phys.meniscus]
    s = utils.getStress()
    res = dict(label=label, iter=O.iter, porosity=porosity(), p_contact_Pa=-(s[0, 0] + s[1, 1] + s[2, 2]) / 3.0,
               countReal=len(real), avgNumInteractions=utils.avgNumInteractions(),
               avgNumInteractions_skipFree=utils.avgNumInteractions(skipFree=True),
               z_touching=2.0 * len(touching) / N, z_meniscus=2.0 * len(men) / N,
               meniscus_at_contact=len(men) - len(men_gap), meniscus_at_gap=len(men_gap),
               real_at_gap_without_meniscus=len(dry_gap), interactions_total=len(O.interactions))
    print("COUNT " + json.dumps(res), flush=True)
    with open(os.path.join(OUT, f"packing_{label}.txt"), "w") as f:
        H = O.cell.hSize
        f.write("# YADE packing (bench/yade/coordination.py): line 2 = cell matrix H row-major; x y z r (m)\n")
        f.write(" ".join(repr(H[a, b]) for a in range(3) for b in range(3)) + "\n")
        for b in O.bodies:
            x = O.cell.wrap(b.state.pos)
            f.write(f"{x[0]!r} {x[1]!r} {x[2]!r} {b.shape.radius!r}\n")
    return res


results = dict(N=N, kappa=KAPPA, E_Pa=E, p_Pa=P, F=F, u_c_Pa=UC, packing=PACKING, max_steps=MAXSTEPS, dt_s=O.dt, counts=[])
O.run(MAXSTEPS, True)
print(f"dry: {MAXSTEPS} steps, porosity {porosity():.4f}", flush=True)
results["counts"].append(count("dry"))

# the capillary set-up, first with the capillary law dead (YADE's example runs its dry phases so)
bo1.aabbEnlargeFactor = F
ig2.interactionDetectionFactor = F
law.neverErase = True
O.run(10, True)  # the enlarged bounds and detections take effect
results["counts"].append(count("dry_capillary_setup"))
cap.capillaryPressure = UC
cap.dead = False
newton.damping = 0.2
O.run(10, True)
results["counts"].append(count("wet_first_steps"))
O.run(MAXSTEPS, True)
results["counts"].append(count("wet"))
cap.createDistantMeniscii = True
O.run(1, True)
cap.createDistantMeniscii = False
results["counts"].append(count("wet_distant_menisci_created"))
O.run(MAXSTEPS, True)
results["counts"].append(count("wet_distant_menisci_held"))
with open(os.path.join(OUT, "coordination.json"), "w") as f:
    json.dump(results, f, indent=1)
print("RESULT " + json.dumps(results), flush=True)
