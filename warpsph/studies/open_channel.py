"""The open channel (the scene ``open_channel``): its checks at the default and driven by the two
pressures, and the temperature next to the inlet and the outlet at kB T > 0, with the flow and
nearly without it (study, where it fails)."""

import numpy as np

from warpsph.studies.registry import register, run_case

THERMAL_KT = 4e-12  # J: the thermal speed a fifth of the inflow's mean at 16 across
CASES = (("Re = 5, kB T = 0", {}),
         ("Re = 5, driven by the two pressures, from rest", {"drive": "pressure"}),
         ("Re = 5, kB T > 0", {"kT": THERMAL_KT, "frames": 200}),
         ("Re = 0.01, kB T > 0", {"kT": THERMAL_KT, "frames": 200, "reynolds": 0.01, "mach": 4e-5}))  # c kept


def open_channel(table: dict, device: str, log=print):
    table["cases"] = []
    for label, over in CASES:
        row = run_case("open_channel", over, device, log)
        row["label"] = label
        table["cases"].append(row)
        log(f"open-channel, {label}: " + "; ".join(f"{c['quantity']}: {c['value']:.3g}" for c in row["checks"]))


def chart_open_channel(tables: list, axes):
    for table in tables:
        row = table["cases"][0]
        y = (np.arange(len(row["profile"])) + 0.5) / len(row["profile"])
        axes[0].plot(y, np.array(row["profile"]) / np.mean(row["exact"]), "o", ms=4,
                     label=f"SPH, time mean in the developed part ({table['device']})")
        axes[0].plot(y, np.array(row["exact"]) / np.mean(row["exact"]), "-", lw=0.8, label="Poiseuille")
        for k, row in enumerate(r for r in table["cases"] if "temperature_ratio" in r):
            axes[1].errorbar(np.arange(3) + 0.1 * k, row["temperature_ratio"], yerr=row["temperature_error"],
                             fmt="o", capsize=3, label=row["label"])
    axes[0].set(xlabel="y / W", ylabel="v_x / U", title="open channel, 16 across: the developed profile")
    axes[1].axhspan(0.97, 1.03, color="0.9", zorder=0)
    axes[1].set(xticks=range(3), xticklabels=["inlet", "developed", "outlet"], ylabel="m <dv^2> / kB T",
                title="temperature a support deep at each plane (+-3% shaded)")
    for ax in axes:
        ax.legend(fontsize=7)


def summary_open_channel(table: dict) -> list:
    rows = []
    for row in table["cases"]:  # at kB T > 0 its temperatures (the flow's checks are the default's)
        thermal = "kT" in row["overrides"]
        for c in [c for c in row["checks"] if not thermal or "kB T" in c["quantity"]]:
            rows.append((f"2D open channel, 16 across, {row['label']}: {c['quantity']}", f"{c['value']:.3g}",
                         f"{c['bound']:.3g}" + ("" if c["passed"] else " (fails)")))
    return rows


register("open-channel", open_channel, chart_open_channel, 2, summary_open_channel)
