#!/usr/bin/env bash
# Regenerates liggghts_reference.csv (LIGGGHTS 3.8 oblique-impact reference numbers) in this folder.
#
# Usage: tests/data/impact/regenerate.sh [OUT_CSV]
#   OUT_CSV  output file (default: liggghts_reference.csv beside this script)
#   env DT_CHECK=0  skip the dt/2 rerun of every case (default 1: rerun every case at dt/2, write the
#                   change per row (column dt_half_max_rel_change) and the maximum in the header;
#                   fail if the reference case theta 45, e 0.5, mu 0.5 changes by more than 0.1 %)
#   env DT_DIVISOR=N  dt = t_c/N (default 4000)
#   env LIMITFORCE=on  diagnostic only: LIGGGHTS hertz 'limitForce on' (clip negative normal force);
#                   the committed CSV uses the default (off)
#
# Needs the LIGGGHTS binary `liggghts` in PATH (Debian 12: apt-get install liggghts) and python3
# (standard library only). Installs nothing. Runs serially (one single-process LIGGGHTS run at a time,
# ~1 s each), in a scratch directory that is removed at the end.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
OUT="${1:-$HERE/liggghts_reference.csv}"
die() { echo "regenerate.sh: error: $*" >&2; exit 1; }

command -v liggghts >/dev/null 2>&1 || die "'liggghts' not found in PATH. Install LIGGGHTS 3.8 (Debian 12: apt-get install liggghts)."
command -v python3  >/dev/null 2>&1 || die "'python3' not found (Debian: apt-get install python3)."
for f in in.impact_wall in.impact_pair; do [[ -r "$HERE/$f" ]] || die "deck not found: $HERE/$f"; done

WORK="$(mktemp -d -t liggghts_impact.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
export OMP_NUM_THREADS=1

HERE="$HERE" OUT="$OUT" WORK="$WORK" DT_CHECK="${DT_CHECK:-1}" DT_DIVISOR="${DT_DIVISOR:-4000}" LIMITFORCE="${LIMITFORCE:-off}" python3 - <<'PY'
import math, os, subprocess, sys, datetime, platform

HERE, OUT, WORK = os.environ["HERE"], os.environ["OUT"], os.environ["WORK"]
DT_CHECK = os.environ.get("DT_CHECK", "1") != "0"
DT_DIVISOR = int(os.environ.get("DT_DIVISOR", "4000"))
LIMITFORCE = os.environ.get("LIMITFORCE", "off")

# material and impact parameters (must match the defaults in the decks; passed explicitly anyway)
R, RHO, E, NU, SPEED = 1.0e-3, 2500.0, 1.0e9, 0.3, 0.2
GAP = 1.0e-4 * R                     # initial surface gap, wall and pair
M = RHO * 4.0 / 3.0 * math.pi * R**3
ESTAR = E / (2.0 * (1.0 - NU**2))    # identical materials (LIGGGHTS Yeff for type 1 - type 1, wall included)
STEPS_AFTER_CONTACT = 4 * DT_DIVISOR # = 4 t_c after first contact (contact lasts < 1.4 t_c)

def tc(geom, vn):
    ms, rs = (M, R) if geom == "wall" else (M / 2.0, R / 2.0)
    return 2.87 * (ms**2 / (rs * ESTAR**2 * vn)) ** 0.2

def run(geom, theta, e, mu, dt, steps):
    deck = os.path.join(HERE, "in.impact_" + geom)
    cmd = ["liggghts", "-in", deck, "-log", "none", "-nocite",
           "-var", "theta", repr(theta), "-var", "e", repr(e), "-var", "mu", repr(mu),
           "-var", "dt", "%.10e" % dt, "-var", "steps", str(steps), "-var", "speed", repr(SPEED),
           "-var", "limitforce", LIMITFORCE, "-var", "rad", repr(R), "-var", "dens", repr(RHO), "-var", "ymod", repr(E), "-var", "pois", repr(NU)]
    p = subprocess.run(cmd, cwd=WORK, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0 or "ERROR" in p.stdout:
        sys.exit("regenerate.sh: LIGGGHTS failed: %s\n%s" % (" ".join(cmd), p.stdout[-3000:]))
    res = {}
    for line in p.stdout.splitlines():
        f = line.split()
        if f and f[0] in ("RESULT_INIT", "RESULT_FINAL"):
            res[(f[0], int(f[1]))] = [float(x) for x in f[2:]]
    version = p.stdout.splitlines()[0].strip()
    return res, version

def derived(geom, theta, e, mu, res):
    """final state + derived quantities; keys as the CSV columns"""
    x1i, x1f = res[("RESULT_INIT", 1)], res[("RESULT_FINAL", 1)]
    m = x1f[9]
    # per-atom fields: 0 x 1 y 2 z 3 vx 4 vy 5 vz 6 wx 7 wy 8 wz 9 mass
    row = dict(zip(["vx1", "vy1", "vz1", "wx1", "wy1", "wz1"], x1f[3:9]))
    if geom == "wall":
        # normal n = +z (wall -> sphere), tangent t = +x (initial slip direction)
        if x1f[2] <= R: sys.exit("regenerate.sh: wall theta=%g: sphere still in contact at the end" % theta)
        en = -x1f[5] / x1i[5]
        en_sep = en
        Jn = m * (x1f[5] - x1i[5])
        Jt = -m * (x1f[3] - x1i[3])
        u0 = x1i[3] - R * x1i[7]          # bottom point velocity, x component (wall at rest)
        u1 = x1f[3] - R * x1f[7]
    else:
        x2i, x2f = res[("RESULT_INIT", 2)], res[("RESULT_FINAL", 2)]
        row.update(zip(["vx2", "vy2", "vz2", "wx2", "wy2", "wz2"], x2f[3:9]))
        if x2f[0] - x1f[0] <= 2 * R: sys.exit("regenerate.sh: pair theta=%g: spheres still in contact at the end" % theta)
        # normal n = -x (sphere 2 centre -> sphere 1 centre, initial line of centres), tangent t = +y
        en = -(x1f[3] - x2f[3]) / (x1i[3] - x2i[3])
        # line of centres when the contact ended: free flight after separation, so back-extrapolate
        # d(s) = d_f - g s (d = x2 - x1, g = v2' - v1') to |d(s)| = 2R (smallest s > 0)
        d = [x2f[k] - x1f[k] for k in range(3)]
        g = [x2f[3 + k] - x1f[3 + k] for k in range(3)]
        a = sum(q * q for q in g); b = -2 * sum(p * q for p, q in zip(d, g)); c = sum(p * p for p in d) - 4 * R * R
        sback = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
        dsep = [p - q * sback for p, q in zip(d, g)]
        nsep = [p / math.sqrt(sum(q * q for q in dsep)) for p in dsep]   # unit, sphere 1 -> sphere 2
        en_sep = sum((x1f[3 + k] - x2f[3 + k]) * nsep[k] for k in range(3)) / -(x1i[3] - x2i[3])
        Jn = -m * (x1f[3] - x1i[3])
        Jt = -m * (x1f[4] - x1i[4])
        # contact point of sphere 1 (+R ex) minus contact point of sphere 2 (-R ex), y component
        u0 = (x1i[4] - x2i[4]) + R * (x1i[8] + x2i[8])
        u1 = (x1f[4] - x2f[4]) + R * (x1f[8] + x2f[8])
    # tangential impulse from the spin change (frame-independent; lever arm taken as R, LIGGGHTS uses R - overlap/2):
    # wall Jt_spin = (2/5) m R wy'; pair Jt_spin = -(2/5) m R w1z'; Jn_spin = sqrt(|m dv1|^2 - Jt_spin^2)
    Jts = 0.4 * m * R * (x1f[7] - x1i[7] if geom == "wall" else -(x1f[8] - x1i[8]))
    J2 = sum((m * (x1f[3 + k] - x1i[3 + k]))**2 for k in range(3))
    Jns = math.sqrt(max(J2 - Jts * Jts, 0.0))
    row.update(Jts=Jts, ratio_spin=Jts / (mu * Jns) if mu > 0 else float("nan"))
    row.update(en=en, en_sep=en_sep, beta=-u1 / u0, Jn=Jn, Jt=Jt, ratio=Jt / (mu * Jn) if mu > 0 else float("nan"),
               regime="sticking" if math.tan(math.radians(theta)) < 3.5 * mu * (1.0 + e) else "sliding")
    return row

grid = [(th, e, mu) for (e, mu) in [(0.5, 0.5), (0.2, 0.3), (0.8, 0.1), (0.5, 1.0)]
        for th in ([5, 15, 30, 45, 60, 75, 85] if (e, mu) == (0.5, 0.5) else [15, 30, 45, 60, 75])]

rows, checks, version = [], [], None
for geom in ("wall", "pair"):
    for (th, e, mu) in grid:
        vn = SPEED * math.cos(math.radians(th))   # normal approach speed (relative, for the pair)
        t_c = tc(geom, vn)
        dt = t_c / DT_DIVISOR
        steps = int(math.ceil(GAP / vn / dt)) + STEPS_AFTER_CONTACT
        res, version = run(geom, th, e, mu, dt, steps)
        row = derived(geom, th, e, mu, res)
        row.update(geometry=geom, theta=th, e=e, mu=mu, dt=dt, steps=steps)
        rows.append(row)
        print("%s theta=%2d e=%.1f mu=%.1f dt=%.4e steps=%d  e_n=%.5f beta_t=%+.5f Jt/(mu Jn)=%.5f %s"
              % (geom, th, e, mu, dt, steps, row["en"], row["beta"], row["ratio"], row["regime"]), file=sys.stderr)
        if DT_CHECK:
            res2, _ = run(geom, th, e, mu, dt / 2.0, 2 * steps)
            r2 = derived(geom, th, e, mu, res2)
            vscale = SPEED / (1.0 if geom == "wall" else 2.0)
            dv = max(abs(r2[k] - row[k]) for k in row if k[0] == "v" and k[1] in "xyz") / vscale
            dw = max(abs(r2[k] - row[k]) for k in row if k[0] == "w" and k[1] in "xyz") * R / vscale
            den = abs(r2["en"] - row["en"]) / row["en"]
            dra = abs(r2["ratio"] - row["ratio"]) / abs(row["ratio"])
            dbe = abs(r2["beta"] - row["beta"])
            checks.append((max(dv, dw, den, dra), dv, dw, den, dra, dbe, geom, th, e, mu))
            row["dtchk"] = checks[-1][0]

hdr = []
hdr.append("# LIGGGHTS reference: oblique impacts, Hertz-Mindlin (pair_style gran model hertz tangential history;")
hdr.append("#   wall: fix wall/gran model hertz tangential history primitive type 1 zplane 0.0; fix nve/sphere; no gravity,")
hdr.append("#   no rolling friction, no cohesion, limitForce off (default), tangential_damping on (default))")
hdr.append("# LIGGGHTS version: %s" % version)
if LIMITFORCE != "off":
    hdr.append("# DIAGNOSTIC RUN: limitForce %s (negative normal force clipped); not the reference" % LIMITFORCE)
try:
    pkg = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "liggghts"], stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True).stdout.strip()
except OSError:
    pkg = ""
hdr.append("# binary: %s%s" % (subprocess.run(["sh", "-c", "command -v liggghts"], stdout=subprocess.PIPE, text=True).stdout.strip(),
                                 (" (Debian package liggghts %s)" % pkg) if pkg else ""))
hdr.append("# date: %s; machine: nproc=%d, uname -m=%s; serial runs (1 MPI rank)"
           % (datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"), os.cpu_count(), platform.machine()))
hdr.append("# regenerate: bash tests/data/impact/regenerate.sh   (decks: in.impact_wall, in.impact_pair)")
hdr.append("# material (one atom type, wall same type): R = 1e-3 m, density 2500 kg/m^3 (m = %.10e kg), E = 1e9 Pa, nu = 0.3," % M)
hdr.append("#   E* = E/(2(1-nu^2)) = %.10e Pa for sphere-sphere AND sphere-wall; G* = E/(4(2-nu)(1+nu)); omega0 = 0" % ESTAR)
hdr.append("# wall: centre (0,0,1.0001 R), v0 = (0.2 sin th, 0, -0.2 cos th) m/s; wall plane z = 0 at rest")
hdr.append("# pair: sphere 1 centre (-(R+gap/2),0,0), v0 = (+0.1 cos th, +0.1 sin th, 0); sphere 2 centre (+(R+gap/2),0,0),")
hdr.append("#   v0 = (-0.1 cos th, -0.1 sin th, 0) m/s; gap = 1e-4 R; relative speed 0.2 m/s")
hdr.append("# dt = t_c/%d, t_c = 2.87 (m*^2/(R* E*^2 v_n))^(1/5), v_n = 0.2 cos th (relative), m* = m, R* = R (wall)," % DT_DIVISOR)
hdr.append("#   m* = m/2, R* = R/2 (pair); steps = ceil(gap/(v_n dt)) + %d (4 t_c after first contact; contact has ended)" % STEPS_AFTER_CONTACT)
hdr.append("# columns v*/w*: final velocity (m/s) / angular velocity (rad/s) of sphere 1 (and 2), global x,y,z axes")
hdr.append("# normal_restitution_measured: wall -vz'/vz0; pair -(v1x'-v2x')/(v1x0-v2x0) (along the initial line of centres x)")
hdr.append("# normal_restitution_sep_normal: pair -(g'.n_sep)/(g0.ex), g = v1 - v2, n_sep = unit vector sphere 1 -> sphere 2")
hdr.append("#   along the line of centres at the end of contact (back-extrapolated free flight); wall: same as measured")
hdr.append("# tangential_restitution_contact_point beta_t = -u'/u0, u = slip velocity of the contact point:")
hdr.append("#   wall u = vx - R wy (sphere bottom point, wall at rest); pair u = (v1y - v2y) + R (w1z + w2z)")
hdr.append("#   (sphere 1 point at +R ex minus sphere 2 point at -R ex); u0 = 0.2 sin th (wall) / 0.2 sin th (pair); full R used")
hdr.append("# Jn_N_s, Jt_N_s: impulse on sphere 1 from its velocity change J = m (v' - v0): Jn = J.n with n = +z (wall) / -x (pair)")
hdr.append("#   (normal pointing into sphere 1), Jt = -J.t with t = +x (wall) / +y (pair) (initial slip direction; Jt > 0 opposes it)")
hdr.append("# Jt_spin_N_s = (2/5) m R wy' (wall) / -(2/5) m R w1z' (pair): tangential impulse from the torque (does not mix in the")
hdr.append("#   normal impulse when the pair's line of centres turns during contact); Jt_spin_over_mu_Jn = Jt_spin/(mu Jn_spin),")
hdr.append("#   Jn_spin = sqrt(|m (v1' - v10)|^2 - Jt_spin^2)")
hdr.append("# Jt_over_mu_Jn = Jt/(friction Jn); regime: rigid-body theory, sticking if tan(th) < (7/2) mu (1+e), else sliding")
hdr.append("#   (wall: m* = m, m_t = 2m/7; pair relative motion: m* = m/2, m_t = m/7; both give the same 7/2 criterion)")
if checks:
    worst = max(checks)
    hdr.append("# dt/2 check (every case rerun with dt/2, 2x steps): max change %.2e (velocities / (0.2 or 0.1 m/s)) %.2e (R w / (0.2 or 0.1 m/s)),"
               % (max(c[1] for c in checks), max(c[2] for c in checks)))
    hdr.append("#   (dt_half_max_rel_change per row = max of those two and the next two; beta_t is compared as an absolute change)")
    hdr.append("#   rel. change e_n %.2e, rel. change Jt/(mu Jn) %.2e, abs. change beta_t %.2e; worst case %s th=%d e=%g mu=%g"
               % (max(c[3] for c in checks), max(c[4] for c in checks), max(c[5] for c in checks), worst[6], worst[7], worst[8], worst[9]))
    rest = sorted(checks)[:-1]
    if rest:
        hdr.append("#   all other cases: max change %.2e (worst %s th=%d e=%g mu=%g); the worst case jumps between two stick/slip"
                   % (rest[-1][0], rest[-1][6], rest[-1][7], rest[-1][8], rest[-1][9]))
        hdr.append("#   branches at any dt (~0.5 % in spin at t_c/1000 ... t_c/32000): compare it at 1 %")
cols = ["geometry", "theta_deg", "restitution", "friction", "dt_s", "steps",
        "vx1_m_s", "vy1_m_s", "vz1_m_s", "wx1_rad_s", "wy1_rad_s", "wz1_rad_s",
        "vx2_m_s", "vy2_m_s", "vz2_m_s", "wx2_rad_s", "wy2_rad_s", "wz2_rad_s",
        "normal_restitution_measured", "normal_restitution_sep_normal", "tangential_restitution_contact_point",
        "Jn_N_s", "Jt_N_s", "Jt_over_mu_Jn", "Jt_spin_N_s", "Jt_spin_over_mu_Jn", "regime", "dt_half_max_rel_change"]
keys = ["geometry", "theta", "e", "mu", "dt", "steps", "vx1", "vy1", "vz1", "wx1", "wy1", "wz1",
        "vx2", "vy2", "vz2", "wx2", "wy2", "wz2", "en", "en_sep", "beta", "Jn", "Jt", "ratio", "Jts", "ratio_spin", "regime", "dtchk"]
def fmt(v):
    if isinstance(v, str): return v
    if isinstance(v, int): return str(v)
    return "%.10g" % v
with open(OUT, "w") as f:
    f.write("\n".join(hdr) + "\n")
    f.write(",".join(cols) + "\n")
    for r in rows:
        f.write(",".join(fmt(r[k]) if k in r else "" for k in keys) + "\n")
print("regenerate.sh: wrote %s (%d rows)" % (OUT, len(rows)), file=sys.stderr)
for c in sorted(checks)[-8:]:
    print("dt/2 check: max %.2e dv %.2e dw %.2e den %.2e dratio %.2e dbeta %.2e  %s th=%d e=%g mu=%g" % c, file=sys.stderr)
for c in checks:
    if (c[7], c[8], c[9]) == (45, 0.5, 0.5) and c[0] > 1e-3:
        sys.exit("regenerate.sh: dt/2 check failed for %s theta 45 e 0.5 mu 0.5: change %.3e > 1e-3" % (c[6], c[0]))
PY
