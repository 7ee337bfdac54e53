"""
A robustness campaign over Rohrs' uncertainty box
==================================================

``examples/rohrs_campaign.toml`` draws the plant's gain, the fast pair and a delay; each
sample gets the exact Theorem 1 verdict, the small-gain peak, the delay margin and its
responses. The campaign runs here on 200 samples in this process (``workers=1``; with more
workers, or ``scheduler="tcp://HOST:PORT"``, the same chunks go to a Dask cluster), and its
table is read back from the Parquet parts.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from aodi.campaign import load_campaign, read_nominal, read_table, run_campaign, summarize_campaign

here = Path.cwd()
root = next(p for p in [here, *here.parents] if (p / "examples" / "rohrs_campaign.toml").exists())
spec = load_campaign(root / "examples" / "rohrs_campaign.toml").with_options(samples=200, chunk=50)
out = Path(tempfile.mkdtemp()) / "rohrs"
info = run_campaign(spec, out, workers=1)
table = read_table(out)
summary = summarize_campaign(spec, table, info, read_nominal(out, spec))
lo, hi = summary.p_stable_ci95
print(f"P(stable) = {summary.p_stable:.3f}, 95 % interval [{lo:.3f}, {hi:.3f}]")

names = list(spec.uncertain)
stable = table.column("stable").to_numpy(zero_copy_only=False).astype(bool)
a, b = (table.column(n).to_numpy() for n in names[:2])
fig, ax = plt.subplots(figsize=(6, 4))
ax.scatter(a[stable], b[stable], s=8, label="stable")
ax.scatter(a[~stable], b[~stable], s=8, marker="x", label="unstable")
ax.set_xlabel(names[0])
ax.set_ylabel(names[1])
ax.legend()
fig.tight_layout()
