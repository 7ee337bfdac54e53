"""A two-cart campaign's rate: samples per second on one core and on the local cluster.

Run:  python benchmarks/bench_campaign_rate.py [SAMPLES] [REF]   (defaults 1000, 70776d9)

The shipped campaign (examples/two_cart_campaign.toml: the carts over a box of springs
and dampers, the 0.05 s actuator delay, 20 s at 1 ms). Printed:

* one core: ``evaluate_chunk`` on 200 samples in this process (verdicts, and for a
  stable sample its two 20 s simulations), per sample and apart: the three verdicts
  (Theorem 1, the small-gain peak, the delay margin) on the same samples;
* the local cluster: ``run_campaign`` of SAMPLES samples on the two local Dask workers
  into a temporary folder (worker start-up included), samples per second, against twice
  the one-core rate (what the two workers could give).

* the same one-core work on the code of REF (a temporary ``git worktree``, its ``src``
  first on the path, the same virtual environment, in a fresh process), and the ratio.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from aodi.analysis import closed_loop_stability, delay_margin, small_gain
from aodi.campaign import load_campaign, run_campaign
from aodi.campaign.evaluate import evaluate_chunk
from aodi.loop import ClosedLoop

ROOT = Path(__file__).resolve().parents[1]
#: One core's rate on 200 samples, printed in ms a sample (run in a checkout's process).
ONE_CORE = """
import time
from pathlib import Path
from aodi.campaign import load_campaign
from aodi.campaign.evaluate import evaluate_chunk
spec = load_campaign(Path({path!r}))
evaluate_chunk(spec, [0, 1])
t0 = time.perf_counter()
evaluate_chunk(spec, list(range(10, 210)))
print((time.perf_counter() - t0) / 200)
"""


def _one_core_at(ref: str, config: Path) -> float:
    """Seconds a sample on one core with the code of commit *ref*."""
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(old),
                        ref], check=True)  # fmt: skip
        try:
            env = dict(os.environ, PYTHONPATH=str(old / "src"))
            code = ONE_CORE.format(path=str(config))
            for _ in range(2):  # the first run compiles (or loads) that checkout's kernels
                out = subprocess.run([sys.executable, "-c", code], check=True, env=env,
                                     capture_output=True, text=True).stdout  # fmt: skip
            return float(out.strip().splitlines()[-1])
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=True)  # fmt: skip


def main(n: int, ref: str) -> None:
    config = ROOT / "examples" / "two_cart_campaign.toml"
    spec = load_campaign(config)
    evaluate_chunk(spec, [0, 1])  # compiled code loaded, the design's realisations cached
    samples = list(range(10, 210))
    t0 = time.perf_counter()
    rows = evaluate_chunk(spec, samples)
    one = (time.perf_counter() - t0) / len(samples)
    stable = sum(bool(r.stable) for r in rows)

    t0 = time.perf_counter()
    for i in samples:
        loop = ClosedLoop(spec.analysis.design, spec.plant(spec.parameters(i)))
        if closed_loop_stability(loop).stable:
            delay_margin(loop)
        small_gain(loop)
    verdicts = (time.perf_counter() - t0) / len(samples)
    print(f"one core: {one * 1e3:.1f} ms a sample ({1 / one:.0f} samples/s; {stable} of "
          f"{len(samples)} stable), of which the verdicts {verdicts * 1e3:.1f} ms")  # fmt: skip

    with tempfile.TemporaryDirectory() as tmp:
        info = run_campaign(spec.with_options(samples=n, chunk=25), Path(tmp) / "run",
                            workers=2)  # fmt: skip
    rate = info.n_computed / info.seconds
    print(f"local cluster, 2 workers: {n} samples in {info.seconds:.1f} s, {rate:.0f} samples/s "
          f"({rate / (2 / one):.0%} of twice the one-core rate)")  # fmt: skip
    for total in (1e5, 1e6):
        print(f"  {total:.0e} samples at that rate: {total / rate / 60:.1f} min")
    former = _one_core_at(ref, config)
    print(f"one core at {ref}: {former * 1e3:.1f} ms a sample; this checkout is "
          f"{former / one:.2f}x faster")  # fmt: skip


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000,
         sys.argv[2] if len(sys.argv) > 2 else "70776d9")  # fmt: skip
