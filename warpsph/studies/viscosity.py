"""Validation studies of two fluids of different viscosity: the two-layer Poiseuille and Couette
channels against the layered start-up at three resolutions and three viscosity ratios, and the
Rayleigh-Taylor growth rate against the viscous dispersion relation, with and without tension."""

import numpy as np

from warpsph.measure import convergence_order
from warpsph.scenarios.rayleigh_taylor import NO_GROWTH
from warpsph.studies.registry import register, run_case

RATIOS = (1, 10, 100)  # mu_b / mu_a (issue 45)


def layered_channels(table: dict, device: str, log=print, resolutions: tuple = (20, 40, 80), couette_at: int = 40,
                     ratios: tuple = RATIOS):
    """Two-layer Poiseuille at each viscosity ratio and resolution, two-layer Couette at ``couette_at``
    across (or the finest of ``resolutions``): the relative L2 error of v_x against the layered
    start-up at each output time (the last the steady state). The viscous step makes ratio 100 at
    40 and 80 across GPU runs (1.3 and 5.1 million steps)."""
    runs = table.setdefault("runs", {})
    couette = couette_at if couette_at in resolutions else max(resolutions)
    for ratio in ratios:
        for name, ns in (("poiseuille", resolutions), ("couette", (couette,))):
            for n in ns:
                r = runs[f"{name}_{ratio}_{n}"] = run_case(name, {"viscosity_ratio": ratio, "n_across": n}, device,
                                                           log)
                log(f"{name}, mu_b / mu_a = {ratio}, {n} across: L2 error "
                    + " ".join(f"{e:.2e}" for e in r["l2_error"]) + f" ({r['wall_s']:.0f} s)")


def chart_layered_channels(tables: list, axes):
    for table in tables:
        runs = table["runs"]
        for ratio, marker in zip(RATIOS, "os^"):
            rows = sorted((r for key, r in runs.items() if key.startswith(f"poiseuille_{ratio}_")),
                          key=lambda r: r["overrides"]["n_across"])
            ns = [r["overrides"]["n_across"] for r in rows]
            axes[0].loglog(ns, [r["l2_error"][-1] for r in rows], marker + "-",
                           label=f"{table['device']}, mu_b / mu_a = {ratio}")
            couette = [r for key, r in runs.items() if key.startswith(f"couette_{ratio}_")]
            for r in couette:
                axes[1].semilogy(r["time"], r["l2_error"], marker + "--", label=f"{table['device']}, Couette {ratio}")
            at40 = runs.get(f"poiseuille_{ratio}_40")
            if at40:
                axes[1].semilogy(at40["time"], at40["l2_error"], marker + "-",
                                 label=f"{table['device']}, Poiseuille {ratio}")
    axes[0].axhline(0.01, color="k", lw=0.8)
    axes[0].set(xlabel="particles across", ylabel="steady relative L2 error", title="two-layer Poiseuille")
    axes[1].axhline(0.02, color="k", lw=0.8)
    axes[1].set(xlabel="t [s]", ylabel="relative L2 error", title="start-up, 40 across")
    for ax in axes:
        ax.legend(fontsize=6)


def summary_layered_channels(table: dict) -> list:
    runs, rows = table["runs"], []
    for ratio in RATIOS:
        keyed = sorted((r["overrides"]["n_across"], r) for key, r in runs.items()
                       if key.startswith(f"poiseuille_{ratio}_"))
        ns, steady = [n for n, _ in keyed], [r["l2_error"][-1] for _, r in keyed]
        order = f" (order {convergence_order(ns, steady):.2f})" if len(ns) > 1 else ""
        rows.append((f"two-layer Poiseuille, mu_b / mu_a = {ratio}: steady relative L2 error at "
                     f"{' / '.join(map(str, ns))} across", " / ".join(f"{e:.2g}" for e in steady) + order,
                     "1% at 40 across"))
        for name in ("poiseuille", "couette"):
            r = runs.get(f"{name}_{ratio}_40")
            if r:
                rows.append((f"two-layer {name}, mu_b / mu_a = {ratio}, 40 across: relative L2 error at t = "
                             + ", ".join(f"{t:g}" for t in r["time"]) + " s",
                             ", ".join(f"{e:.2g}" for e in r["l2_error"]),
                             "start-up 2%; steady " + ("1%" if name == "poiseuille" else "0.5%")))
    return rows


register("layered-channels", layered_channels, chart_layered_channels, 2, summary_layered_channels)

# (nu [m^2/s], wavelength [m]) of ../shared/REFERENCES.md: rho 1 under 3, g = 9.81, equal nu
CASES = ((1e-4, 0.1), (1e-3, 0.1), (1e-2, 0.1), (1e-2, 0.05))
TENSIONS = (0.5, 0.8, 1.25)  # k / k_c (issue 45)


def rayleigh_taylor(table: dict, device: str, log=print, resolutions: tuple = (32, 64), tension_at: tuple = (32, 64),
                    forms: str = "central,morris"):
    """The growth rate of each case at each resolution (particles per wavelength) and viscous form,
    and of nu = 1e-3, lambda = 0.1 with tension at k / k_c = TENSIONS (at each of ``tension_at``
    per wavelength, the central form)."""
    runs = table.setdefault("runs", {})
    for form in forms.split(","):
        for nu, wavelength in CASES:
            for n in resolutions:
                over = {"nu": nu, "n_x": n, "dx": wavelength / n, "viscous_form": form}
                r = runs[f"{form}_{nu:g}_{wavelength:g}_{n}"] = run_case("rayleigh_taylor", over, device, log)
                log(f"Rayleigh-Taylor, {form}, nu = {nu:g}, lambda = {wavelength:g}, {n} per wavelength: "
                    f"{r['rate']:.4g} / {r['exact_rate']:.4g} 1/s ({r['wall_s']:.0f} s)")
    for ratio in TENSIONS:
        for n in tension_at:
            over = {"nu": 1e-3, "n_x": n, "dx": 0.1 / n, "k_over_kc": ratio}
            r = runs[f"tension_{ratio:g}_{n}"] = run_case("rayleigh_taylor", over, device, log)
            log(f"Rayleigh-Taylor, k / k_c = {ratio:g}, {n} per wavelength: {r['rate']:.4g} / {r['exact_rate']:.4g} 1/s")


def chart_rayleigh_taylor(tables: list, axes):
    growing = [r for r in TENSIONS if r < 1]
    for table in tables:
        runs = table["runs"]
        cases = {k: r for k, r in runs.items() if not k.startswith("tension")}
        coarsest = min(k.split("_")[-1] for k in cases)
        for key, r in cases.items():
            form, nu, wavelength, n = key.split("_")
            case = [f"{c[0]:g}_{c[1]:g}" for c in CASES].index(f"{nu}_{wavelength}")
            axes[0].plot(case + (0.1 if form == "central" else -0.1), r["rate"] / r["exact_rate"],
                         "o" if n == coarsest else "s", color="C0" if form == "morris" else "C1",
                         label=f"{table['device']}, {form}, {n} per wavelength")
            if form == "central" and n == coarsest:
                axes[1].semilogy(np.asarray(r["time"]) * r["exact_rate"], np.asarray(r["amplitude"]) * 2 * np.pi
                                 / float(wavelength), label=f"nu = {nu}, lambda = {wavelength}, {n} per wavelength")
        for k, ratio in enumerate(growing):
            for key, r in runs.items():
                if key.startswith(f"tension_{ratio:g}_"):
                    axes[0].plot(len(CASES) + k, r["rate"] / r["exact_rate"], "D" if key.endswith(coarsest) else "v",
                                 color="C2", label=f"{table['device']}, central, tension, {key.split('_')[-1]} per wavelength")
    handles, labels = axes[0].get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    axes[0].legend(unique.values(), unique.keys(), fontsize=6)
    axes[0].axhspan(0.9, 1.1, color="0.9")
    axes[0].axhline(1.0, color="k", lw=0.8)
    axes[0].set_xticks(range(len(CASES) + len(growing)), [f"nu {c[0]:g}\nlambda {c[1]:g}" for c in CASES]
                       + [f"k / k_c {r:g}\nnu 0.001" for r in growing], fontsize=7)
    axes[0].set(ylabel="n / n_exact", title="Rayleigh-Taylor growth rate")
    t = np.linspace(0, 4, 50)
    axes[1].semilogy(t, 0.01 * np.exp(t), "k:", label="exp(n_exact t)")
    axes[1].axhline(0.1, color="k", lw=0.8)
    axes[1].set(xlabel="n_exact t", ylabel="k a", title="amplitude (central form)")
    axes[1].legend(fontsize=6)


def summary_rayleigh_taylor(table: dict) -> list:
    runs, rows = table["runs"], []
    for form in ("morris", "central"):
        for nu, wavelength in CASES:
            found = sorted((int(k.split("_")[-1]), r) for k, r in runs.items()
                           if k.startswith(f"{form}_{nu:g}_{wavelength:g}_"))
            if found:
                rows.append((f"Rayleigh-Taylor ({form}), nu = {nu:g}, lambda = {wavelength:g}: n / n_exact at "
                             f"{' / '.join(str(n) for n, _ in found)} per wavelength (n_exact = "
                             f"{found[0][1]['exact_rate']:.4g} 1/s)",
                             " / ".join(f"{r['rate'] / r['exact_rate']:.3f}" for _, r in found), "within 10%"))
    for ratio in TENSIONS:
        found = sorted((int(k.split("_")[-1]), r) for k, r in runs.items() if k.startswith(f"tension_{ratio:g}_"))
        if found:
            growing = found[0][1]["exact_rate"] > 0
            measured = " / ".join(f"{r['rate'] / r['exact_rate']:.3f}" if growing else f"{r['checks'][0]['value']:.3g}"
                                  for _, r in found)
            rows.append((f"Rayleigh-Taylor with tension, k / k_c = {ratio:g}: "
                         + (f"n / n_exact (n_exact = {found[0][1]['exact_rate']:.4g} 1/s)" if growing
                            else "largest k a") + f" at {' / '.join(str(n) for n, _ in found)} per wavelength",
                         measured, "within 10%" if growing else f"no growth (k a <= {NO_GROWTH:g} k a0)"))
    return rows


register("rayleigh-taylor", rayleigh_taylor, chart_rayleigh_taylor, 2, summary_rayleigh_taylor)
