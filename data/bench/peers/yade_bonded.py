# YADE 2023.02 peer deck of the bonded benchmark (data/bench/bonded8k.toml): CohFrictMat bonds with moments.
# Benchmark B (YADE): bonded-particle (cemented) sample, unconfined uniaxial compression
# between two plates. Bonds: CohFrictMat / CohFrictPhys with
# Law2_ScGeom6D_CohFrictPhys_CohesionMoment (normal + shear force, bending + twisting
# moment, bond breaks at normal/shear strength) -- the YADE analogue of a BPM.
# Packing: gravity-settled packing written by yade_packing.py (packing_settled_yade.txt),
# cut flat at z_centre < ZCUT; all pairs closer than (f-1)*(R1+R2) get a bond (f=1.05).
# Usage: NSTEPS=10000 yade -j1 -n -x yade_bonded.py
import os, time, math
from yade import utils

NSTEPS = int(os.environ.get('NSTEPS', '10000'))
PACK = os.environ.get('PACK', 'packing_settled_yade.txt')
ZCUT = float(os.environ.get('ZCUT', '0.036'))
F_DET = 1.05                       # interaction detection factor for bonding
V_PLATE = 0.02                     # top plate speed [m/s]

t0 = time.time()
cem = O.materials.append(CohFrictMat(young=1e8, poisson=0.3, density=2650,
        frictionAngle=math.atan(0.5), isCohesive=True,
        normalCohesion=1e6, shearCohesion=1e6,       # bond strengths [Pa] (x rmin^2 -> force)
        momentRotationLaw=True, alphaKr=2.0, alphaKtw=2.0,
        etaRoll=-1, etaTwist=-1, label='cement'))
steel = O.materials.append(FrictMat(young=1e8, poisson=0.3, density=7800,
        frictionAngle=math.atan(0.5), label='plate'))

sph = []
with open(PACK) as f:
    for line in f:
        if line.startswith('#'):
            continue
        x, y, z, r = map(float, line.split())
        if z < ZCUT:
            sph.append(utils.sphere((x, y, z), r, material=cem))
ids = O.bodies.append(sph)
N = len(ids)
ztop = max(O.bodies[i].state.pos[2] + O.bodies[i].shape.radius for i in ids)
bottom = utils.wall(0.0, axis=2, material=steel)
top = utils.wall(ztop, axis=2, material=steel)
O.bodies.append(bottom)
topId = O.bodies.append(top)
O.bodies[topId].state.vel = Vector3(0, 0, -V_PLATE)   # kinematic plate

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=F_DET, label='bo1s'), Bo1_Wall_Aabb()],
                          label='collider'),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=F_DET, label='ig2ss'),
         Ig2_Wall_Sphere_ScGeom()],
        [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True,
                                                  setCohesionOnNewContacts=False, label='ip2c'),
         Ip2_FrictMat_FrictMat_FrictPhys()],
        [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True,
                                                   always_use_moment_law=True, label='law'),
         Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=0.2, gravity=(0, 0, 0), label='newton'),
]
O.dynDt = False
O.dt = 0.5 * utils.PWaveTimeStep()

def bonds():
    nb = 0; nc = 0
    for i in O.interactions:
        if not i.isReal:
            continue
        if isinstance(i.phys, CohFrictPhys):
            if i.phys.cohesionBroken:
                nc += 1
            else:
                nb += 1
    return nb, nc

# bonding step: create cohesive interactions, then reset detection factors
O.step()
ip2c.setCohesionNow = False
bo1s.aabbEnlargeFactor = 1.0
ig2ss.interactionDetectionFactor = 1.0
nb0, _ = bonds()
t_setup = time.time() - t0
H0 = O.bodies[topId].state.pos[2]
print('BENCH yade_bonded N=%d bonds=%d (%.2f per particle) dt=%g steps=%d threads=%d setup_s=%.2f H0=%.5f'
      % (N, nb0, 2.0 * nb0 / N, O.dt, NSTEPS, O.numThreads, t_setup, H0))

t1 = time.time()
O.run(NSTEPS, True)
wall = time.time() - t1
nb1, nc1 = bonds()
H1 = O.bodies[topId].state.pos[2]
Ftop = O.forces.f(topId)[2]
area = 0.044 * 0.044
print('BENCH_RESULT code=yade scene=bonded_ucs N=%d bonds_initial=%d bonds_intact_end=%d broken=%d '
      'steps=%d dt=%g wall_s=%.3f pstep_per_s=%.4g strain=%.4f plate_stress_Pa=%.4g'
      % (N, nb0, nb1, nb0 - nb1, NSTEPS, O.dt, wall, N * NSTEPS / wall,
         (H0 - H1) / H0, Ftop / area))
