"""What the outputs of a `sphheat run` cost: the paper's case R with its outputs against the same
case with every output off, both through the CLI, alternating, in this one session.

The case is examples/cases/paper_r.toml (68,921 particles, 200 steps to t = 0.2): fields every 10
steps plus the five listed times (.vtu with T, T_exact, error, q and class), probes every step (the
nearest particle, the interpolation and the exact solution at three points) and the errors against
the exact solution at every field output. The bare run is the same file with

    [output] every = 0, times = [], probes = [], exact = "none", fields = false, heat_rates = false

so it writes nothing but run.json and boundaries.csv's temperature rows at step 0 and the last
step (heat_rates = false: no heat rates, no per-step heat balance). The stepping time of each run
is `wall_time_s.stepping` of its run.json (set-up is `wall_time_s.setup`); the overhead is

    (stepping with outputs - stepping bare) / (set-up + stepping with outputs)

i.e. the share of the whole run that the outputs take, medians over ``--repeats`` pairs. The
CPU seconds of each child process (user + system, all its threads) are printed too: on a shared
machine they vary less than wall times. The load average is printed before and after.

Run:  python examples/output_benchmark.py [--repeats 5] [--threads 2] [--sphheat PATH] [--case FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent


def bare_case(text: str) -> str:
    """The case text with its [output] table replaced by one that writes next to nothing."""
    head = re.split(r"^\[output\]\s*$", text, flags=re.M)[0]
    return head + '[output]\nevery = 0\ntimes = []\nprobes = []\nexact = "none"\nfields = false\nheat_rates = false\n'


def run(sphheat: str, case: Path, out: Path, threads: int) -> dict:
    if out.exists():
        shutil.rmtree(out)
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sphheat, "run", str(case), "--out", str(out), "--threads", str(threads), "--quiet"],
                   check=True, env=env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    j = json.loads((out / "run.json").read_text())
    size = sum(p.stat().st_size for p in out.iterdir())
    return {"setup": j["wall_time_s"]["setup"], "stepping": j["wall_time_s"]["stepping"], "bytes": size, "cpu": cpu,
            "fields": len(list(out.glob("fields_*.vtu")))}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--case", type=Path, default=HERE / "cases" / "paper_r.toml")
    ap.add_argument("--sphheat", default=shutil.which("sphheat") or "sphheat")
    ap.add_argument("--extra", default="", help="lines added to the [output] table of the run with outputs "
                    "(e.g. 'precision = \"float32\"')")
    args = ap.parse_args(argv)

    text = args.case.read_text()
    with tempfile.TemporaryDirectory(prefix="sphheat_output_bench_") as tmp:
        tmpd = Path(tmp)
        full = tmpd / "full.toml"
        bare = tmpd / "bare.toml"
        full.write_text(text + ("\n" + args.extra.replace("\\n", "\n") + "\n" if args.extra else ""))
        bare.write_text(bare_case(text))
        load0 = os.getloadavg()[0]
        rows = {"outputs": [], "bare": []}
        for _ in range(args.repeats):  # alternating, so both see the same load
            rows["outputs"].append(run(args.sphheat, full, tmpd / "out_full", args.threads))
            rows["bare"].append(run(args.sphheat, bare, tmpd / "out_bare", args.threads))
        load1 = os.getloadavg()[0]

    med = {k: {m: statistics.median(r[m] for r in v) for m in ("setup", "stepping", "bytes", "cpu")} for k, v in rows.items()}
    o, b = med["outputs"], med["bare"]
    share = (o["stepping"] - b["stepping"]) / (o["setup"] + o["stepping"])
    print(f"case {args.case.name}, {args.threads} threads, medians of {args.repeats} alternating pairs; "
          f"load average {load0:.1f} before, {load1:.1f} after")
    print("| run | set-up s | stepping s | run s | cpu s | files MB | field files |")
    print("|---|---|---|---|---|---|---|")
    for k in ("outputs", "bare"):
        m = med[k]
        print(f"| {k} | {m['setup']:.3f} | {m['stepping']:.3f} | {m['setup'] + m['stepping']:.3f} | {m['cpu']:.2f} | "
              f"{m['bytes'] / 1e6:.1f} | {rows[k][0]['fields']} |")
    print("stepping times, outputs: " + " ".join(f"{r['stepping']:.3f}" for r in rows["outputs"]))
    print("stepping times, bare:    " + " ".join(f"{r['stepping']:.3f}" for r in rows["bare"]))
    print(f"outputs take {o['stepping'] - b['stepping']:.3f} s of a {o['setup'] + o['stepping']:.3f} s run: "
          f"{100 * share:.1f} % (target <= 20 %)")
    print(f"CPU time (both threads and the writer, set-up included): {o['cpu']:.2f} s against {b['cpu']:.2f} s bare: "
          f"outputs {100 * (o['cpu'] - b['cpu']) / o['cpu']:.1f} % of it")
    sys.stdout.flush()
    return {"medians": med, "runs": rows, "share": share}


if __name__ == "__main__":
    main()
