"""docs/distributed.md: the decomposition measured on this machine, and a model of its scaling.

From the repository root, after `cargo build --release -p sphi-mpi` (and OpenMPI's mpirun):

    python3 tools/distributed.py [--quick] [--out docs/distributed.md]

runs `sph2d-mpi` (the Taylor-Green vortex at 256^2) and `sph3d-mpi` (the 3D vortex at 32^3)
on 1, 2 and 4 ranks (4 oversubscribes the 2 cores here), reads each run's `ranks.csv` and
summary line, and derives from those measured costs (seconds per particle-step, bytes per
ghost per step) the model of strong and weak scaling to 1000 ranks for the 3D vortex at 256^3
and 512^3 that the page tabulates. Standard library only.
"""
import argparse, csv, math, os, subprocess, sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release")
WORK = os.path.join(ROOT, "target", "distributed")

# The interconnect of the model: HDR InfiniBand, 200 Gb/s per port, nodes on HDR100
# (100 Gb/s = 12.5 GB/s) as on the Alliance's Narval cluster; MPI latency 1.5 us per message
# (RDMA port-to-port latency is below 1 us; the software path adds to it). 64 ranks per node
# share the node's injection bandwidth.
NODE_BANDWIDTH = 12.5e9
RANKS_PER_NODE = 64
LATENCY = 1.5e-6
# Messages per step (mpi/src/rank.rs, mpi/src/exchange.rs): the migration (2 all-to-alls over
# every rank), 12 exchanges with the neighbouring ranks only (their messages overlap: 2
# latencies each), and all-reduces: one status and one count round, one status per exchange,
# the final status, the time step (2) and the remeshing's status.
ALLTOALLS = 2
EXCHANGES = 12
ALLREDUCES = 1 + 1 + 12 + 1 + 2 + 1
# The neighbour radius over the spacing at h/dx 3 (G9's support 2h, a skin of 10 %).
RADIUS = 6.6


def run(cmd, out):
    os.makedirs(out, exist_ok=True)
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{p.stderr}")
    line = p.stdout.strip().splitlines()[-1]
    with open(os.path.join(out, "ranks.csv")) as f:
        ranks = list(csv.DictReader(f))
    return line, ranks


def mpirun(k, program, args, out):
    cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-n", str(k),
           os.path.join(BIN, program)] + args + ["--quiet", "--out", out]
    return run(cmd, out)


def wall(line):
    # "... | 22.3 s, 6.763e4 particle-steps/s"
    last = line.rsplit(" | ", 1)[-1]
    return float(last.split(" s,")[0]), float(last.split(", ")[1].split()[0])


def measure(quick):
    rows = []
    cases = [
        ("2D", "sph2d-mpi", ["taylor-green", "--resolution", "128" if quick else "256",
                             "--t-end", "0.006", "--outputs", "1"]),
        ("3D", "sph3d-mpi", ["taylor-green", "--resolution", "32", "--t-end",
                             "0.02" if quick else "0.04", "--outputs", "1"]),
    ]
    for dim, program, args in cases:
        for k in (1, 2, 4):
            out = os.path.join(WORK, f"{dim}-{k}")
            line, ranks = mpirun(k, program, args, out)
            rows.append((dim, args[2], k, line, ranks))
    return rows


def measured_table(rows):
    out = ["| case | ranks | own particles per rank | ghosts per rank | exchanges per step | "
           "kB sent per step per rank | share of step time in exchanges | step time per "
           "step, s | summary wall, s | particle-steps/s |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for dim, n, k, line, ranks in rows:
        own = "/".join(r["particles"] for r in ranks)
        ghosts = "/".join(r["ghosts"] for r in ranks)
        ex = ranks[0]["exchanges_per_step"]
        kb = "/".join(f"{float(r['bytes_sent_per_step']) / 1e3:.0f}" for r in ranks)
        share = "/".join(f"{float(r['exchange_share']):.2f}" for r in ranks)
        steps = max(int(r["steps"]) for r in ranks)
        per_step = max(float(r["step_seconds"]) for r in ranks) / max(steps, 1)
        w, rate = wall(line)
        case = f"{dim} Taylor-Green, N = {n}"
        out.append(f"| {case} | {k} | {own} | {ghosts} | {ex} | {kb} | {share} | "
                   f"{per_step:.3f} | {w:.1f} | {rate:.3g} |")
    return "\n".join(out)


def speedup(rows, dim):
    """One rank's step time over two ranks' (the slower rank's)."""
    t = {}
    for d, _, k, _, ranks in rows:
        if d == dim and k in (1, 2):
            t[k] = max(float(r["step_seconds"]) / max(int(r["steps"]), 1) for r in ranks)
    return t[1] / t[2]


def costs(rows):
    """Seconds per particle-step on one rank (3D) and bytes per ghost per step (3D, 2 ranks)."""
    one = next(r for r in rows if r[0] == "3D" and r[2] == 1)[4][0]
    tp = float(one["step_seconds"]) / (int(one["particles"]) * int(one["steps"]))
    two = next(r for r in rows if r[0] == "3D" and r[2] == 2)[4]
    # What a rank receives is what its peers send for its ghosts.
    sent = sum(float(r["bytes_sent_per_step"]) for r in two)
    ghosts = sum(int(r["ghosts"]) for r in two)
    return tp, sent / ghosts


def step_time(n, k, tp, bg, cubes):
    """Seconds per step of the 3D vortex at n^3 on k ranks: (compute, communication)."""
    rows = math.floor(n / RADIUS)
    c = n / rows  # a cell row's thickness in particles
    if cubes:
        side = round(k ** (1 / 3))
        if side ** 3 != k or side > rows:
            return None
        a = n / side
        own = a ** 3
        ghosts = (a + 2 * c) ** 3 - own
    else:
        if k > rows:
            return None
        own = n ** 3 / k
        ghosts = 2 * c * n * n if k > 1 else 0.0
    # The ghosts' rows are cut from a rank's Verlet list: it computes its own particles.
    compute = own * tp
    beta = NODE_BANDWIDTH / min(k, RANKS_PER_NODE)
    # Each ghost's numbers, and its record once in the migration (3D + 7 numbers).
    volume = ghosts * (bg + 16 * 8)
    latency = (ALLTOALLS * (k - 1) + EXCHANGES * 2) * LATENCY \
        + ALLREDUCES * 2 * math.log2(max(k, 2)) * LATENCY
    comm = volume / beta + (latency if k > 1 else 0.0)
    return compute, comm, ghosts


def model_tables(tp, bg):
    lines = []
    for n in (256, 512):
        rows = math.floor(n / RADIUS)
        lines.append(f"\n**{n}^3** ({n ** 3:.3g} particles, {rows} cell rows of {n / rows:.1f} "
                     f"spacings; one rank: {n ** 3 * tp:.0f} s per step)\n")
        lines.append("| ranks | decomposition | ghosts per rank | compute, s/step | "
                     "communication, s/step | efficiency |")
        lines.append("|---|---|---|---|---|---|")
        serial = n ** 3 * tp
        for k in (8, 27, 64, 216, 512, 1000):
            for cubes in (False, True):
                t = step_time(n, k, tp, bg, cubes)
                name = "cubes" if cubes else "slabs"
                if t is None:
                    if not cubes:
                        lines.append(f"| {k} | slabs | – | – | – | refused: more ranks than "
                                     f"the {rows} rows |")
                    continue
                lines.append(f"| {k} | {name} | {t[2]:.3g} | {t[0]:.3g} | {t[1]:.3g} | "
                             f"{serial / k / (t[0] + t[1]):.2f} |")
    # Weak scaling: 64^3 own particles per rank, cubes.
    lines.append("\n**Weak scaling**, 64^3 particles per rank in cubes (the box grows with the "
                 "ranks):\n")
    lines.append("| ranks | box | compute, s/step | communication, s/step | efficiency |")
    lines.append("|---|---|---|---|---|")
    for side in (1, 2, 4, 8, 10):
        k = side ** 3
        n = 64 * side
        t = step_time(n, k, tp, bg, True)
        own = 64 ** 3 * tp
        lines.append(f"| {k} | {n}^3 | {t[0]:.3g} | {t[1]:.3g} | {own / (t[0] + t[1]):.2f} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "distributed.md"))
    a = ap.parse_args()
    rows = measure(a.quick)
    tp, bg = costs(rows)
    notes = open(os.path.join(ROOT, "tools", "distributed_notes.md")).read()
    page = notes.format(
        measured=measured_table(rows),
        speedup2d=f"{speedup(rows, '2D'):.2f}",
        speedup3d=f"{speedup(rows, '3D'):.2f}",
        tp=f"{tp * 1e6:.0f}",
        bg=f"{bg:.0f}",
        model=model_tables(tp, bg),
        bandwidth=f"{NODE_BANDWIDTH / 1e9:.1f}",
        per_node=RANKS_PER_NODE,
        latency=f"{LATENCY * 1e6:.1f}",
        alltoalls=ALLTOALLS,
        exchanges=EXCHANGES,
        allreduces=ALLREDUCES,
    )
    with open(a.out, "w") as f:
        f.write(page)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
