#!/usr/bin/env python3
"""Stability map of a pbdwood solver over the step size and the stiffness.

Runs `pbdwood run` on copies of SCENE with every elastic modulus (E_L, E_R, E_T, G_LR, G_LT,
G_RT) scaled by each factor and `pbd` set to one step of each size per frame, the loads applied
in full at t = 0 (no ramp), damping as given. Each run's static answer (the same scene in
`"mode": "static"`) is the reference. Prints a markdown table: per stiffness factor and step,
"blow-up" (exit code 3), or the settled load-handle displacement over the static one, with the
worst relative residual of the global solver's steps.

  /usr/bin/python3 experiments/stability_map.py scenes/spruce-cantilever.json \
      --pbdwood build/pbdwood/pbdwood --handle tip --end-time 1.0

--solver gauss-seidel maps the Gauss-Seidel solver instead (one iteration per substep, `--steps`
read as substeps of 1/60 s frames).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

from pbd_convergence import handle_displacement

MODULI = ["E_L", "E_R", "E_T", "G_LR", "G_LT", "G_RT"]


def run(pbdwood, scene, workdir, name):
    path = os.path.join(workdir, name + ".json")
    out = os.path.join(workdir, name)
    with open(path, "w") as f:
        json.dump(scene, f)
    p = subprocess.run([pbdwood, "run", path, "--out", out, "--quiet", "--vtk-frames", "1"],
                       capture_output=True, text=True)
    if p.returncode == 3:
        return None
    if p.returncode != 0:
        sys.exit(f"{path}: pbdwood failed ({p.returncode}): {p.stderr.strip()}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--pbdwood", required=True)
    ap.add_argument("--handle", required=True)
    ap.add_argument("--end-time", type=float, default=1.0)
    ap.add_argument("--solver", default="global", choices=["global", "gauss-seidel"])
    ap.add_argument("--factors", default="0.01,0.1,1,10,100")
    ap.add_argument("--steps", default="1/240,1/60,1/15,0.25",
                    help="step sizes [s] (global) or substeps per 1/60 s frame (gauss-seidel)")
    ap.add_argument("--damping-per-s", type=float, default=51.29,
                    help="mass-proportional damping rate [1/s]")
    ap.add_argument("--moduli", default="",
                    help="E_L,E_R,E_T,G_LR,G_LT,G_RT of the scene's material [Pa], if it names "
                         "only a preset (the factors scale these)")
    args = ap.parse_args()

    with open(args.scene) as f:
        base = json.load(f)
    spacing = base.get("pbd", {}).get("spacing_m", 0.01)
    moduli = dict(zip(MODULI, map(float, args.moduli.split(",")))) if args.moduli else {
        k: base["material"][k] for k in MODULI if k in base["material"]}
    if set(moduli) != set(MODULI):
        sys.exit(f"{args.scene}: material: give all of {', '.join(MODULI)} (or --moduli)")
    for load in base.get("loads", []):
        load["ramp_s"] = 0
    base["end_time_s"] = args.end_time
    factors = [float(x) for x in args.factors.split(",")]
    steps = [eval(x, {}, {}) for x in args.steps.split(",")]  # fractions like 1/60

    rows = []
    with tempfile.TemporaryDirectory() as work:
        for fi, factor in enumerate(factors):
            scene = json.loads(json.dumps(base))
            scene["material"].update({k: v * factor for k, v in moduli.items()})
            static = json.loads(json.dumps(scene))
            static["pbd"] = {"spacing_m": spacing, "mode": "static", "dt_s": args.end_time}
            ref = run(args.pbdwood, static, work, f"static{fi}")
            w_ref = handle_displacement(ref, args.handle)[2]
            cells = []
            for si, step in enumerate(steps):
                s = json.loads(json.dumps(scene))
                if args.solver == "global":
                    s["pbd"] = {"spacing_m": spacing, "dt_s": step, "substeps": 1,
                                "damping_per_s": args.damping_per_s, "tolerance": 1e-3}
                else:
                    s["pbd"] = {"solver": "gauss-seidel", "spacing_m": spacing, "dt_s": 1 / 60,
                                "substeps": int(step), "iterations": 1,
                                "damping_per_s": args.damping_per_s}
                summary = run(args.pbdwood, s, work, f"run{fi}_{si}")
                if summary is None:
                    cells.append("blow-up")
                    continue
                ratio = handle_displacement(summary, args.handle)[2] / w_ref
                conv = summary.get("convergence", {})
                extra = (f", residual {conv['worst_relative_residual']:.0e}" if conv else "")
                cells.append(f"{ratio:.4f}{extra}" + ("" if summary["at_rest"] else " (moving)"))
            rows.append((factor, cells))
    label = "step [s]" if args.solver == "global" else "substeps per 1/60 s frame"
    print(f"| stiffness factor \\ {label} | " + " | ".join(args.steps.split(",")) + " |")
    print("|---" * (len(steps) + 1) + "|")
    for factor, cells in rows:
        print(f"| {factor:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
