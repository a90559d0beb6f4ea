"""The accuracy figure: error against cost, one curve per knob."""

from dryconv.studies.accuracy.design import KNOB_LABEL, OUTPUTS
from dryconv.studies.accuracy.compare import output_label


def setting_text(knob, s):
    if knob == "window":
        return "full" if s == "full" else f"first {s:g}"
    return f"{s:g}"



def pct(x, ref):
    return 100.0 * x / abs(ref) if ref else float("nan")



COLORS = {"stride": "C0", "dt": "C1", "N": "C2", "window": "C3", "skin": "C4"}


def plot(result, path):
    import matplotlib
    matplotlib.use("agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    ncol = 4
    nrow = len(result) * (-(-len(OUTPUTS) // ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.3 * nrow))
    row = 0
    for inertial, entry in result.items():
        for k, out in enumerate(OUTPUTS):
            ax = axes[row + k // ncol, k % ncol]
            pv, pe = entry["paper"][out]
            ax.axhline(pct(pe, pv), color="0.4", lw=1.0, ls=":")
            for knob, points in entry["knobs"].items():
                pts = points   # in the order of the settings
                color = COLORS[knob]
                x = [p["best"] for p in pts]
                stat = [pct(p["cmp"][out]["stat"], p["cmp"][out]["ref"]) for p in pts]
                ax.plot(x, stat, color=color, ls="--", lw=0.8, marker="o", mfc="none", ms=3.5)
                sys_pts = [(p["best"], abs(pct(p["cmp"][out]["sys"], p["cmp"][out]["ref"])), p)
                           for p in pts if not p["ref"]]
                sys_pts = [(xi, max(yi, 1e-4), p) for xi, yi, p in sys_pts]
                ax.plot([xi for xi, _, _ in sys_pts], [yi for _, yi, _ in sys_pts], color=color,
                        lw=1.4, marker="o", ms=4)
                for xi, yi, p in sys_pts:
                    ax.annotate(setting_text(knob, p["setting"]).replace("first ", ""),
                                (xi, yi), fontsize=6, color=color, xytext=(2, 2),
                                textcoords="offset points")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(f"I = {inertial:g}: {output_label(out)}", fontsize=9)
            ax.set_xlabel("production wall time, best-part (s, 1 core)", fontsize=8)
            ax.set_ylabel("error / |reference|  (%)", fontsize=8)
            ax.tick_params(labelsize=7)
        row += -(-len(OUTPUTS) // ncol)
    handles = [Line2D([], [], color=COLORS[k], lw=1.4, marker="o", ms=4, label=KNOB_LABEL[k])
               for k in COLORS]
    handles += [Line2D([], [], color="k", lw=1.4, marker="o", ms=4,
                       label="|systematic error| (value - ref; strides: no noise in it)"),
                Line2D([], [], color="k", lw=0.8, ls="--", marker="o", mfc="none", ms=3.5,
                       label="statistical error of the difference (ref: its own)"),
                Line2D([], [], color="0.4", lw=1.0, ls=":",
                       label="paper protocol's statistical error (5000 grains, 10 strain)")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle("What accuracy costs in time: error against production wall time (at the speed of "
                 "each case's fastest part), one curve per knob (labels: settings; an error of exactly 0 is drawn at 1e-4 %)",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.98))
    fig.savefig(path, dpi=110)
    plt.close(fig)

