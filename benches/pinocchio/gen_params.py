#!/usr/bin/env python3
"""Reads flatarm robot YAML files and writes the parameter file that bench.cpp reads.

    python3 gen_params.py OUT.txt ROBOT.yaml...

For every robot the file holds its links (length, mass, centre of mass, barycentric inertia,
counterweight mass and distance), its gravity (0 for `plane: horizontal`) and two check states
with reference results computed here, independently of Pinocchio:

- `zero`: q = 0 and random qd, qdd;
- `random`: random q, qd, qdd;

each with the joint torques tau = M qdd + b + g, the bias b + g (tau at qdd = 0) and the full mass
matrix M(q). The references come from d'Alembert's principle over the point masses and link
inertias of the planar chain (`dalembert` below). Before writing, M and tau are also checked
(1e-12 relative) against the closed form of docs/physics.md built on flatarm's own `D_k`, `S_k`,
`J_k` (`closed_form`), so the reading of the YAML here is the project's.

Needs only PyYAML. The format is plain whitespace-separated text, one record a line:

    robot NAME N GRAVITY
    link LENGTH MASS COM INERTIA CW_MASS CW_DISTANCE      (N lines)
    check LABEL
    q ...  / v ... / a ... / tau ... / bias ...           (N numbers each)
    M ...                                                 (N*N numbers, row-major)
"""

import math
import random
import sys

import yaml

STANDARD_GRAVITY = 9.80665  # core/src/spec.rs



def absolute(q, v, a):
    """The absolute angles, velocities and accelerations: prefix sums of the relative ones."""
    th, w, al = [], [], []
    t = wt = at = 0.0
    for qk, vk, ak in zip(q, v, a):
        t += qk
        wt += vk
        at += ak
        th.append(t)
        w.append(wt)
        al.append(at)
    return th, w, al

def load_robot(path):
    with open(path, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    plane = doc["plane"]
    if plane == "horizontal":
        gravity = 0.0
    elif plane == "vertical":
        gravity = float(doc.get("gravity", STANDARD_GRAVITY))
    else:
        raise SystemExit(f"{path}: unknown plane {plane!r}")
    links = []
    for l in doc["links"]:
        cw = l.get("counterweight") or {}
        links.append(
            dict(
                length=float(l["length"]),
                mass=float(l["mass"]),
                com=float(l["com"]),
                inertia=float(l["inertia"]),
                cw_mass=float(cw.get("mass", 0.0)),
                cw_distance=float(cw.get("distance", 0.0)),
            )
        )
    return doc["name"], links, gravity


def bodies(links):
    """The rigid bodies of the chain as (link index, mass, offset along the link, inertia about
    its own centre of mass): each link's own mass at +com, its counterweight at -distance."""
    out = []
    for k, l in enumerate(links):
        out.append((k, l["mass"], l["com"], l["inertia"]))
        if l["cw_mass"] != 0.0:
            out.append((k, l["cw_mass"], -l["cw_distance"], 0.0))
    return out


def dalembert(links, gravity, q, v, a):
    """Joint torques and mass matrix of the planar chain from first principles.

    A point at offset r along link k sits at p = sum_{l<k} a_l e(th_l) + r e(th_k) with
    e(th) = (cos th, sin th), th_k = q_1 + ... + q_k. Its Jacobian column for joint i <= k is
    dp/dq_i = sum_{i<=l<k} a_l e'(th_l) + r e'(th_k), e' = (-sin, cos), and its acceleration is
    sum_{l<k} a_l u_l + r u_k with u = thdd e' - thd^2 e. Virtual work gives
    tau_i = sum_bodies m (dp/dq_i).(pdd + g y) + I_G thdd_k [i <= k] and
    M_ij = sum_bodies m (dp/dq_i).(dp/dq_j) + I_G [i <= k][j <= k].
    """
    n = len(links)
    th, w, al = absolute(q, v, a)
    e = [(math.cos(x), math.sin(x)) for x in th]
    ep = [(-s, c) for (c, s) in e]
    u = [
        (al[k] * ep[k][0] - w[k] ** 2 * e[k][0], al[k] * ep[k][1] - w[k] ** 2 * e[k][1])
        for k in range(n)
    ]
    tau = [0.0] * n
    M = [[0.0] * n for _ in range(n)]
    for k, m, r, inertia in bodies(links):
        # Acceleration of the point (gravity as an upward acceleration of the base).
        ax, ay = 0.0, gravity
        for l in range(k):
            ax += links[l]["length"] * u[l][0]
            ay += links[l]["length"] * u[l][1]
        ax += r * u[k][0]
        ay += r * u[k][1]
        # Jacobian columns i = k, k-1, ..., 0 (columns beyond k are zero).
        cols = [None] * (k + 1)
        jx, jy = r * ep[k][0], r * ep[k][1]
        cols[k] = (jx, jy)
        for i in range(k - 1, -1, -1):
            jx += links[i]["length"] * ep[i][0]
            jy += links[i]["length"] * ep[i][1]
            cols[i] = (jx, jy)
        for i in range(k + 1):
            ci = cols[i]
            tau[i] += m * (ci[0] * ax + ci[1] * ay) + inertia * al[k]
            row = M[i]
            for j in range(k + 1):
                cj = cols[j]
                row[j] += m * (ci[0] * cj[0] + ci[1] * cj[1]) + inertia
    return tau, M


def closed_form(links, gravity, q, v, a):
    """docs/physics.md, with flatarm's D_k, S_k, J_k (core/src/mass.rs): h_kk = J_k,
    h_ij = h_ji = a_i S_j (i < j); M_ij = sum_{k>=i, l>=j} h_kl cos(th_k - th_l), and from the tip
    inward tau_k = tau_(k+1) + row_k with
    row_k = sum_j h_kj (cos(th_k - th_j) thdd_j + sin(th_k - th_j) thd_j^2) + g S_k cos(th_k)."""
    n = len(links)
    S, J = [0.0] * n, [0.0] * n
    distal = 0.0
    for k in range(n - 1, -1, -1):
        l = links[k]
        S[k] = l["mass"] * l["com"] - l["cw_mass"] * l["cw_distance"] + distal * l["length"]
        J[k] = (
            l["inertia"]
            + l["mass"] * l["com"] ** 2
            + l["cw_mass"] * l["cw_distance"] ** 2
            + distal * l["length"] ** 2
        )
        distal += l["mass"] + l["cw_mass"]
    th, w, al = absolute(q, v, a)

    def h(i, j):
        if i == j:
            return J[i]
        return links[i]["length"] * S[j] if i < j else links[j]["length"] * S[i]

    H = [[h(k, l) for l in range(n)] for k in range(n)]
    # G_kl = h_kl cos(th_k - th_l); M_ij = sum_{k>=i} sum_{l>=j} G_kl by suffix sums.
    G = [[H[k][l] * math.cos(th[k] - th[l]) for l in range(n)] for k in range(n)]
    suffix = [[0.0] * (n + 1) for _ in range(n + 1)]
    for k in range(n - 1, -1, -1):
        for l in range(n - 1, -1, -1):
            suffix[k][l] = G[k][l] + suffix[k + 1][l] + suffix[k][l + 1] - suffix[k + 1][l + 1]
    M = [[suffix[i][j] for j in range(n)] for i in range(n)]
    tau = [0.0] * n
    acc = 0.0
    for k in range(n - 1, -1, -1):
        row = gravity * S[k] * math.cos(th[k])
        for j in range(n):
            row += G[k][j] * al[j] + H[k][j] * math.sin(th[k] - th[j]) * w[j] ** 2
        acc += row
        tau[k] = acc
    return tau, M


def max_abs(m):
    return max(abs(x) for row in m for x in row)


def fmt(xs):
    return " ".join(repr(float(x)) for x in xs)


def main():
    if len(sys.argv) < 3:
        raise SystemExit("usage: gen_params.py OUT.txt ROBOT.yaml...")
    out_path, paths = sys.argv[1], sys.argv[2:]
    rng = random.Random(20240509)
    lines = []
    for path in paths:
        name, links, gravity = load_robot(path)
        n = len(links)
        lines.append(f"robot {name} {n} {gravity!r}")
        for l in links:
            lines.append(
                "link "
                + fmt([l["length"], l["mass"], l["com"], l["inertia"], l["cw_mass"], l["cw_distance"]])
            )
        for label in ("zero", "random"):
            if label == "zero":
                q = [0.0] * n
            else:
                q = [rng.uniform(-math.pi, math.pi) for _ in range(n)]
            v = [rng.uniform(-3.0, 3.0) for _ in range(n)]
            a = [rng.uniform(-10.0, 10.0) for _ in range(n)]
            tau, M = dalembert(links, gravity, q, v, a)
            bias, _ = dalembert(links, gravity, q, v, [0.0] * n)
            tau_c, M_c = closed_form(links, gravity, q, v, a)
            err_m = max(abs(M[i][j] - M_c[i][j]) for i in range(n) for j in range(n)) / max_abs(M)
            err_t = max(abs(x - y) for x, y in zip(tau, tau_c)) / max(abs(x) for x in tau)
            if max(err_m, err_t) > 1e-12:
                raise SystemExit(
                    f"{path}: d'Alembert and docs/physics.md differ (M {err_m:.3e}, tau {err_t:.3e})"
                )
            print(
                f"  {name} ({label} state): d'Alembert vs docs/physics.md closed form, "
                f"max rel. diff M {err_m:.1e}, tau {err_t:.1e}"
            )
            lines.append(f"check {label}")
            lines.append("q " + fmt(q))
            lines.append("v " + fmt(v))
            lines.append("a " + fmt(a))
            lines.append("tau " + fmt(tau))
            lines.append("bias " + fmt(bias))
            lines.append("M " + fmt(x for row in M for x in row))
    with open(out_path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
