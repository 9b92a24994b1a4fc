"""Draw docs/figures/rohrs.png: python docs/figures/make_rohrs.py (from the repository root)."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import mrac_control as mc
from mrac_control.examples import rohrs_gains, simulate_rohrs, stability_interval

flag = mc.Guards(gain_bound=100.0, bounds={"y": 100.0}, on_divergence="flag")
runs = {"unmodified": simulate_rohrs(100.0, guards=flag),
        "sigma-modification 0.2": simulate_rohrs(100.0, mc.sigma_modification(0.2), guards=flag),
        "e-modification 1.0": simulate_rohrs(100.0, mc.e_modification(1.0), guards=flag)}
low, _, _ = stability_interval()
fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
for name, resp in runs.items():
    k_y, _ = rohrs_gains(resp)
    label = name + (f" (diverges at {resp.divergence.time:.1f} s)" if resp.diverged else "")
    axes[0].plot(resp.time, resp.outputs["y"], lw=0.8, label=label)
    axes[1].plot(resp.time, k_y, lw=1.2, label=name)
axes[1].axhline(low, color="k", ls="--", lw=0.8, label=f"frozen-gain stability limit {low:.2f}")
axes[0].set_ylim(-5, 5)
axes[0].set_ylabel("output y")
axes[0].legend(fontsize=8, loc="upper left")
axes[1].set_ylabel("gain k_y")
axes[1].set_xlabel("t (s)")
axes[1].legend(fontsize=8, loc="lower left")
axes[0].set_title("Rohrs counterexample: the ideal law bursts, the robust laws stay bounded")
fig.tight_layout()
fig.savefig("docs/figures/rohrs.png", dpi=110)
