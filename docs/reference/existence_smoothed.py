"""The existence profile read two ways from a run's particles.csv frames
(docs/reference/existence_smoothed_results.md):

- exact: each sphere's section at x with the pores' shadow, the definition of
  diagnostics::existence (existence.csv), here from the frames only;
- smoothed: the particle as the fluid sees it, its smoothed profile
  phi = (1 + tanh((a - r)/xi))/2 cut off at a + 5 xi (coupling::profile), integrated over
  the plane at x within the pores' shadow. The particles' profiles are summed, not
  capped at 1 as the model's total is.

Both are averaged over the frames in (t - output.existence_window, t], for the bins
(cell centres) within one particle diameter of each face.

    python3 existence_smoothed.py RUN_DIR T1[,T2...]     # times in s
    python3 existence_smoothed.py --check                # the closed forms below

Pure Python (no numpy), standard library only (tomllib: Python >= 3.11)."""

import csv
import math
import sys
import tomllib


def lens(r, dist, big_r):
    """Area common to disks of radii r and big_r whose centres are dist apart."""
    if r <= 0 or dist >= r + big_r:
        return 0.0
    if dist <= abs(big_r - r):
        return math.pi * min(r, big_r) ** 2
    c1 = (dist * dist + r * r - big_r * big_r) / (2 * dist * r)
    c2 = (dist * dist + big_r * big_r - r * r) / (2 * dist * big_r)
    k = (-dist + r + big_r) * (dist + r - big_r) * (dist - r + big_r) * (dist + r + big_r)
    return r * r * math.acos(c1) + big_r * big_r * math.acos(c2) - 0.5 * math.sqrt(max(0.0, k))


def arc_inside(rho, dist, big_r):
    """Length of the circle of radius rho, centred dist from the pore axis, inside the pore disk."""
    if rho <= 0:
        return 0.0
    if dist + rho <= big_r:
        return 2 * math.pi * rho
    if dist >= rho + big_r or rho >= dist + big_r:
        return 0.0
    c = (rho * rho + dist * dist - big_r * big_r) / (2 * rho * dist)
    return 2 * rho * math.acos(max(-1.0, min(1.0, c)))


def smoothed_area(delta, dist, big_r, a, xi, n=400):
    """Integral of phi over the plane delta from the centre, within the pore disk."""
    reach = a + 5 * xi
    if abs(delta) >= reach:
        return 0.0
    rho_max = math.sqrt(reach * reach - delta * delta)
    s, dr = 0.0, rho_max / n
    for i in range(n):
        rho = (i + 0.5) * dr
        phi = 0.5 * (1 + math.tanh((a - math.hypot(rho, delta)) / xi))
        s += phi * arc_inside(rho, dist, big_r) * dr
    return s


def check():
    """A sphere far inside a wide pore: through its middle the smoothed area is
    pi a^2 + pi^3 xi^2 / 12, and over all planes its volume is (4/3) pi a^3 (1 + pi^2 xi^2 / (4 a^2))
    (Sommerfeld's expansion of the Fermi-like tanh profile; exponentially small terms and
    the cut-off at a + 5 xi, 4.5e-5, are left out)."""
    a = 50.0
    for cpd in (6, 9):
        xi = 100.0 / cpd
        mid = smoothed_area(0.0, 0.0, 1e4, a, xi, n=4000)
        want = math.pi * a * a + math.pi**3 * xi * xi / 12
        vol = sum(smoothed_area((i + 0.5) * 0.25 - 200, 0.0, 1e4, a, xi, n=800) * 0.25 for i in range(1600))
        want_vol = 4 / 3 * math.pi * a**3 * (1 + math.pi**2 * xi * xi / (4 * a * a))
        print(f"d/{cpd}: middle plane {mid / (math.pi * a * a):.5f} pi a^2 (closed form "
              f"{want / (math.pi * a * a):.5f}); volume {vol / want_vol:.5f} of the closed form")
        # 1e-3: the cut-off (4e-5 of the area) and the terms Sommerfeld's expansion leaves
        # out, of order exp(-2a/xi) (2.5e-3 at d/6) times a small weight.
        assert abs(mid / want - 1) < 1e-3 and abs(vol / want_vol - 1) < 1e-3
        h = xi
        for out in (0.0, 0.5 * h, 1.5 * h):
            delta = a - out
            ex = lens(math.sqrt(max(0.0, a * a - delta * delta)), 0.0, 1e4)
            sm = smoothed_area(delta, 0.0, 1e4, a, xi, n=4000)
            print(f"  a sphere touching a face, the plane {out / h:.1f} cells out: exact "
                  f"{ex / (math.pi * a * a):.3f} pi a^2, smoothed {sm / (math.pi * a * a):.3f} pi a^2")


def read(run, times):
    sc = tomllib.load(open(f"{run}/scenario.toml", "rb"))
    d = sc["particles"]["diameter"]
    a = d / 2
    h = d / sc["numerics"]["cells_per_diameter"]
    xi = sc["numerics"]["interface_width"] * h
    lx, ly, lz = sc["domain"]["length"]
    m = sc["membrane"]
    big_r = m["pore_diameter"] / 2
    ny, nz = m["pores"]
    x0 = m["center_x"] - m["thickness"] / 2
    x1 = m["center_x"] + m["thickness"] / 2
    # One pore axis in the middle of each cell of the ny x nz lattice (geometry::membrane);
    # its images repeat over the box (ly, lz).
    pores = [((j + 0.5) * ly / ny, (k + 0.5) * lz / nz) for j in range(ny) for k in range(nz)]
    shadow = len(pores) * math.pi * big_r * big_r
    window = sc["output"]["existence_window"]
    dt = sc["numerics"]["dt"]
    frames = {}
    with open(f"{run}/particles.csv") as f:
        rows = csv.reader(f)
        next(rows)
        for row in rows:
            t = float(row[0])
            for tk in times:
                # The steps of (tk - window, tk], as diagnostics::existence::window_opens.
                if tk - window + 0.5 * dt < t <= tk + 0.5 * dt:
                    frames.setdefault(tk, {}).setdefault(t, []).append(tuple(map(float, row[2:5])))
    # existence.csv (every step of each window, exact sections), where the run wrote the time.
    written = {}
    with open(f"{run}/existence.csv") as f:
        rows = list(csv.reader(f))
    for c, name in enumerate(rows[0][1:], start=1):
        tk = float(name.removeprefix("t="))
        written[tk] = {round(float(r[0]) / h - 0.5): float(r[c]) for r in rows[1:]}
    bins = [(i + 0.5) * h for i in range(round(lx / h))]
    near = [x for x in bins if x0 - d < x < x0 or x1 < x < x1 + d]
    print(f"{run}: faces at {x0 * 1e9:.1f} and {x1 * 1e9:.1f} nm, h = xi = {h * 1e9:.2f} nm")
    for tk in times:
        fr = frames.get(tk, {})
        print(f"  t = {tk * 1e6:g} us ({len(fr)} frames)")
        for xb in near:
            exact = smooth = 0.0
            for ps in fr.values():
                for x, y, z in ps:
                    delta = xb - x
                    if abs(delta) >= a + 5 * xi:
                        continue
                    for py, pz in pores:
                        # The nearest image and its eight neighbours (diagnostics::existence):
                        # a profile reaching a + 5 xi can lie over two images of a pore.
                        dy0 = (y - py + ly / 2) % ly - ly / 2
                        dz0 = (z - pz + lz / 2) % lz - lz / 2
                        for jy in (-1, 0, 1):
                            for jz in (-1, 0, 1):
                                dist = math.hypot(dy0 + jy * ly, dz0 + jz * lz)
                                if dist >= big_r + a + 5 * xi:
                                    continue
                                if abs(delta) < a:
                                    exact += lens(math.sqrt(a * a - delta * delta), dist, big_r)
                                smooth += smoothed_area(delta, dist, big_r, a, xi)
            n = max(1, len(fr)) * shadow
            exact, smooth = exact / n, smooth / n
            face = "feed" if xb < x0 else "permeate"
            out = (x0 - xb) if xb < x0 else (xb - x1)
            ratio = f"  ratio {smooth / exact:.2f}" if exact > 0 else ""
            every = next((v for k, v in written.items() if abs(k - tk) < 0.5 * dt), None)
            csv_value = every.get(round(xb / h - 0.5)) if every else None
            scaled = ""
            if csv_value is not None:
                # existence.csv's every-step value times the frames' smoothed/exact ratio.
                est = csv_value * smooth / exact if exact > 0 else float("nan")
                scaled = f"  | existence.csv {csv_value:.3f}, times the ratio {est:.3f}"
            print(f"    {face:8s} face + {out * 1e9:5.1f} nm: exact {exact:.3f}  smoothed {smooth:.3f}{ratio}{scaled}")


if __name__ == "__main__":
    if sys.argv[1:] == ["--check"]:
        check()
    else:
        read(sys.argv[1], [float(t) for t in sys.argv[2].split(",")])
