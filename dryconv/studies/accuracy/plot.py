"""The accuracy figure, drawn from accuracy.csv alone (so it can be redrawn without the cases):
one panel per quantity; in each, every knob is a line of its settings against their cost, the
systematic error (value - reference, in % of the reference) with its statistical error as an
error bar, as they are (an exact zero is drawn at zero); the band is the paper protocol's
statistical error. The two inertial numbers are solid (I = 0.01) and dashed (I = 0.1)."""

import csv

from dryconv.studies.accuracy.design import KNOB_LABEL

COLORS = {"stride": "C0", "dt": "C1", "N": "C2", "window": "C3", "skin": "C4"}
LINESTYLES = ("-", "--", ":")


def setting_text(knob, s):
    if knob == "window":
        return "full" if s == "full" else f"first {s:g}"
    return f"{s:g}"


def pct(x, ref):
    return 100.0 * x / abs(ref) if ref else float("nan")


def read_csv(path):
    """{output: {I: {knob: [rows in file order]}}} of accuracy.csv."""
    table = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            by_i = table.setdefault(row["output"], {}).setdefault(float(row["I"]), {})
            by_i.setdefault(row["knob"], []).append(row)
    return table


def plot(csv_path, png):
    import matplotlib

    matplotlib.use("agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    table = read_csv(csv_path)
    outputs = list(table)
    ncol = 4
    nrow = -(-len(outputs) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.0 * ncol, 3.4 * nrow), squeeze=False)
    inertials = sorted({i for by_i in table.values() for i in by_i})
    for ax, out in zip(axes.flat, outputs):
        for n, inertial in enumerate(inertials):
            style = LINESTYLES[n % len(LINESTYLES)]
            knobs = table[out][inertial]
            band = float(next(iter(knobs.values()))[0]["paper_err"])
            ref_value = abs(float(next(iter(knobs.values()))[0]["ref_value"]))
            half = pct(band, ref_value)
            ax.axhspan(-half, half, color="0.85" if n == 0 else "0.93", zorder=0, lw=0)
            for knob, rows in knobs.items():
                x = [float(r["best_part_wall_s"]) for r in rows]
                y = [pct(float(r["sys"]), float(r["ref_value"])) for r in rows]
                e = [
                    pct(float(r["stat"]), float(r["ref_value"])) if r["reference"] == "0" else 0.0
                    for r in rows
                ]
                ax.errorbar(
                    x,
                    y,
                    yerr=e,
                    color=COLORS[knob],
                    ls=style,
                    lw=1.2,
                    marker="o",
                    ms=3.5,
                    capsize=2,
                    elinewidth=0.8,
                )
        ax.axhline(0.0, color="0.3", lw=0.6)
        ax.set_xscale("log")
        ax.set_title(out, fontsize=10)
        ax.set_xlabel("cost: production wall time (s, 1 core)", fontsize=8)
        ax.set_ylabel("value - reference (% of reference)", fontsize=8)
        ax.tick_params(labelsize=8)
    for ax in list(axes.flat)[len(outputs) :]:
        ax.axis("off")
    handles = [
        Line2D([], [], color=COLORS[k], lw=1.4, marker="o", ms=4, label=KNOB_LABEL[k])
        for k in COLORS
    ]
    handles += [
        Line2D([], [], color="k", ls=LINESTYLES[n], lw=1.2, label=f"I = {i:g}")
        for n, i in enumerate(inertials)
    ]
    handles.append(
        matplotlib.patches.Patch(
            color="0.85", label="paper protocol's statistical " "error (5000 grains, 10 strain)"
        )
    )
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(
        "What accuracy costs: each knob's systematic error against its cost, with its "
        "statistical error",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0.07, 1, 0.97))
    fig.savefig(png, dpi=110)
    plt.close(fig)
