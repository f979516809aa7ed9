"""Chordwise convergence of the control derivatives, uvlm against AVL (optvl), on one
AVL sample file with every surface's Nchordwise multiplied by the given factors
(spanwise as the file), at Mach 0. With the last three factors in ratio 1 : 2 : 4 it
prints each code's Richardson limit (observed order from those three) and the
distance of each code's value at the file's own counts from its limit: where the two
limits agree and the file's counts do not, the difference at the file's counts is
discretisation, and the table says whose. Usage (about 6 min for longwing):

    UVLM_AVL_RUNS=../shared/avl-runs .venv/bin/python tools/avl_chordwise_convergence.py \
        longwing [--factors 1 1.5 3 6] [--alpha 2]

Needs target/release/uvlm (`cargo build --release --features cli`) and optvl in the
venv (`make venv`).
"""
import argparse
import math
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
import test_avl_compare as avl  # noqa: E402


def with_chordwise_factor(text, factor):
    """The AVL text with the Nchordwise of every SURFACE multiplied by `factor`."""
    lines = text.splitlines()
    out, state = [], None
    for line in lines:
        data = line.split("!")[0].split("#")[0].split()
        if data and data[0].upper().startswith("SURF"):
            state = "name"
        elif data and state == "name":
            state = "counts"
        elif data and state == "counts":
            n = round(int(float(data[0])) * factor)
            line = " ".join([str(n)] + data[1:])
            state = None
        out.append(line)
    return "\n".join(out) + "\n"


def richardson(values):
    """Limit and observed order from values at h, h/2, h/4 (None if not monotone)."""
    a, b, c = values
    if (b - a) * (c - b) <= 0:
        return None, None
    ratio = (b - a) / (c - b)
    return c + (c - b) / (ratio - 1.0), math.log2(ratio)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("name")
    ap.add_argument("--factors", type=float, nargs="+", default=[1.0, 1.5, 3.0, 6.0])
    ap.add_argument("--alpha", type=float, default=2.0)
    args = ap.parse_args()
    avl.require_inputs()
    source = (avl.RUNS / f"{args.name}.avl").read_text()
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for f in avl.RUNS.glob("*.dat"):
            (Path(tmp) / f.name).symlink_to(f)
        for k in args.factors:
            folder = Path(tmp) / f"x{k:g}"
            folder.mkdir()
            for f in avl.RUNS.glob("*.dat"):
                (folder / f.name).symlink_to(f)
            variant = folder / f"{args.name}.avl"
            variant.write_text(with_chordwise_factor(source, k))
            ref = avl.avl_results(variant, args.alpha)
            got = avl.uvlm_results(avl.import_avl(variant, folder), args.alpha)
            # CL and Cl per control, where AVL's is not zero by symmetry
            keys = [q for q in ref if "_delta_" in q and q.split("_delta_")[0] in ("CL", "Cl")
                    and abs(ref[q]) > 1e-9]
            rows[k] = {q: (got[q], ref[q]) for q in keys}
            print(f"factor {k:g}: " + ", ".join(
                f"{q} uvlm {got[q]:.5g} AVL {ref[q]:.5g}" for q in keys), flush=True)
    last = args.factors[-3:]
    doubling = len(last) == 3 and all(math.isclose(last[i + 1], 2 * last[i]) for i in range(2))
    print(f"\n{args.name}.avl at alpha {args.alpha:g} deg, Mach 0")
    print("| quantity | factor | uvlm | AVL | uvlm vs AVL |")
    print("|---|---|---|---|---|")
    for q in rows[args.factors[0]]:
        for k in args.factors:
            u, a = rows[k][q]
            print(f"| {q} | {k:g} | {u:.5g} | {a:.5g} | {100 * (u / a - 1):+.1f} % |")
        if not doubling:
            continue
        (lu, pu), (la, pa) = (richardson([rows[k][q][i] for k in last]) for i in (0, 1))
        if lu is None or la is None:
            print(f"| {q} | limit | not monotone | | |")
            continue
        u0, a0 = rows[args.factors[0]][q]
        print(f"| {q} | limit (order {pu:.2f} / {pa:.2f}) | {lu:.5g} | {la:.5g} | "
              f"{100 * (lu / la - 1):+.1f} % |")
        print(f"| {q} | factor {args.factors[0]:g} against own limit | "
              f"{100 * (u0 / lu - 1):+.1f} % | {100 * (a0 / la - 1):+.1f} % | |")


if __name__ == "__main__":
    main()
