"""Figure 3 of Rognon & Einav, PRL 105, 218301 (2010): transients of dry granular convection.

For one case at I = 1e-2 (by default the finished heat case there with the most thermal
numbers, preferring one with transients.dat) it writes postprocess/figures/fig3.png: three
panels (a)-(c), one per thermal number
(default: the case's tau nearest 1, 100 and 1e4), each against the shear strain since heat
started (params.json "start_strain"):
  left axis (log):     q_conv (Eq. 1; Eq. 3 as the thin light line) and q_cond in units of
                       q_s = k_s gradT, STD(T~) in gradT d; q_conv < 0 is drawn as -q_conv,
                       dotted; the dashed line is the average q_conv of summary.json over its
                       window (the best estimate, Eq. (3) on the transients; Eq. (1) on the
                       snapshots for cases without);
  right axis (linear): STD(v~_y) in d/t_i, the filled grey curve.
The rows come from transients.dat (every 0.01 strain). Cases run before it existed have only
fluxes.dat/fluxes.tsv (every 0.1 strain): they are drawn from those, and the title says so.

The picture is redrawn only when stale: older than the case's data, params.json, summary.json,
this script or dryconv/read/tables.py, or drawn for another case or other tau (the PNG records
which); --force redraws.

Usage: python3 -m dryconv fig3 [--case DIR] [--tau T1 T2 T3]
           [--cases-dir DIR ...] [--out DIR] [--force]
"""

import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from PIL import Image  # noqa: E402  (matplotlib's own PNG dependency)

from dryconv.core.layouts import per_tau_name  # noqa: E402
from dryconv.core.naming import short_label  # noqa: E402
from dryconv.core.paths import CASES, FIGURES  # noqa: E402
from dryconv.core.schema import heat_start_strain  # noqa: E402
from dryconv.figures.staleness import newer_than  # noqa: E402
from dryconv.read import tables  # noqa: E402
from dryconv.read.cases import case_folders  # noqa: E402

PAPER_I = 1e-2
PAPER_TAUS = (1.0, 100.0, 1e4)
SOURCES = [os.path.abspath(__file__), os.path.abspath(tables.__file__)]
KEY = "dryconv-inputs"  # PNG text chunk: what the picture was drawn from
COLORS = {
    "q_conv": "C3",
    "q_conv_eq3": "#f4a582",
    "q_cond": "C0",
    "std_theta": "C2",
    "std_vy": "0.6",
}


# --- finding and reading cases -----------------------------------------------------------------


def read_json(case_dir, name):
    with open(os.path.join(case_dir, name)) as f:
        return json.load(f)


def data_file(case_dir):
    """transients.dat if the case has it, else fluxes.dat (same columns, every 0.1 strain)."""
    path = os.path.join(case_dir, "transients.dat")
    return path if os.path.exists(path) else os.path.join(case_dir, "fluxes.dat")


def load(case_dir):
    """A heat case's rows and what describes them, as a dict of columns and metadata."""
    params = read_json(case_dir, "params.json")
    summary = read_json(case_dir, "summary.json")
    taus = [float(t) for t in params["tau"]]
    path = data_file(case_dir)
    if path.endswith("transients.dat"):
        names, data = tables.read_transients(case_dir, taus)
    else:
        names, data = tables.read_fluxes(case_dir, taus)
    strain = data[:, names.index("strain")]
    start = heat_start_strain(params)
    if start is None:  # heat began one row interval before its first row
        start = strain[0] - (strain[1] - strain[0] if len(strain) > 1 else 0.0)
    col = {n: data[:, k] for k, n in enumerate(names)}
    return {
        "dir": case_dir,
        "name": os.path.basename(os.path.normpath(case_dir)),
        "params": params,
        "summary": summary,
        "taus": taus,
        "col": col,
        "x": strain - start,
        "start": start,
        "source": os.path.basename(path),
    }


def field(case, name, tau):
    return case["col"][per_tau_name(name, tau)]


def short_name(summary, taus):
    """A case in a few words for a title (dryconv/core/naming.py)."""
    return short_label(summary["I"], summary["N"], summary.get("seed", 1), taus)


def heat_entry(case, tau):
    for h in case["summary"].get("heat", []):
        if math.isclose(h["tau"], tau, rel_tol=1e-9):
            return h
    return None


def paper_case(cases_dirs):
    """The finished heat case at I = 1e-2 under cases_dirs with the most tau; among those, one
    with transients.dat before one without, then the most grains, then the first seed (the
    picture stays when more seeds are run), then the longest run."""
    best, best_key = None, None
    for folder in (f for d in cases_dirs for f in case_folders(d)):
        s = read_json(folder, "summary.json")
        if not s.get("heat") or not math.isclose(s["I"], PAPER_I, rel_tol=1e-6):
            continue
        span = s["strain_avg"][1]
        key = (
            len(s["heat"]),
            os.path.exists(os.path.join(folder, "transients.dat")),
            s["N"],
            -s.get("seed", 1),
            span,
            folder,
        )
        if best_key is None or key > best_key:
            best, best_key = folder, key
    return best


def chosen_taus(available, wanted=None):
    """The tau to draw. Given ones must be the case's own; by default the ones nearest (in log)
    to 1, 100 and 1e4, each used once, so a case with 1, 10, 100 gives all three."""
    available = sorted(available)
    if wanted:
        out = []
        for t in wanted:
            match = [a for a in available if math.isclose(a, t, rel_tol=1e-6)]
            if not match:
                raise ValueError(
                    f"tau = {t:g} is not one of the case's "
                    f"({', '.join(f'{a:g}' for a in available)})"
                )
            out.append(match[0])
        return out
    left, out = list(available), []
    for target in PAPER_TAUS:
        if not left:
            break
        near = min(left, key=lambda a: abs(math.log10(a) - math.log10(target)))
        left.remove(near)
        out.append(near)
    return sorted(out)


# --- staleness ---------------------------------------------------------------------------------


def up_to_date(png, inputs, key=""):
    """The picture exists, is newer than every input, and was drawn from `key`."""
    if not newer_than([png], inputs):
        return False
    try:
        with Image.open(png) as im:
            return im.text.get(KEY, "") == key
    except OSError:
        return False


def save(fig, png, key):
    fig.savefig(png, dpi=fig.dpi, metadata={KEY: key})
    plt.close(fig)


# --- the picture -------------------------------------------------------------------------------


def plot_signed_log(ax, x, y, color, label, lw=1.2):
    """y on a log axis as |y|: solid between two positive rows, dotted where either is negative
    (a log axis has no negative side, and convection does reverse for a while now and then)."""
    a = np.abs(y)
    pts = np.column_stack([x, np.where(a > 0, a, np.nan)])
    segments = np.stack([pts[:-1], pts[1:]], axis=1)
    negative = (y[:-1] < 0) | (y[1:] < 0)
    for mask, style, width, text in (
        (~negative, "-", lw, label),
        (negative, ":", 0.9 * lw, f"$-${label} (where < 0)"),
    ):
        if mask.any():
            ax.add_collection(
                LineCollection(
                    segments[mask], colors=color, linestyles=style, linewidths=width, label=text
                )
            )
    ax.autoscale_view()


def log_limits(*series):
    """Bottom at a decade under the smallest typical value, so that a q_conv dipping through 0
    does not drag the axis down to 1e-8."""
    lows, highs = [], []
    for y in series:
        a = np.abs(y[np.isfinite(y) & (y != 0)])
        if a.size:
            lows.append(np.percentile(a, 10))
            highs.append(a.max())
    return 10 ** math.floor(math.log10(min(lows)) - 0.5), 10 ** math.ceil(math.log10(max(highs)))


def draw_panel(ax, case, tau, letter):
    x = case["x"]
    q_conv, q_cond = field(case, "q_conv", tau), field(case, "q_cond", tau)
    std_theta, std_vy = field(case, "std_theta", tau), case["col"]["std_vy"]
    right = ax.twinx()
    right.fill_between(
        x, 0, std_vy, color=COLORS["std_vy"], alpha=0.35, lw=0, label=r"STD($\tilde v_y$) (right)"
    )
    right.set_ylim(0, 1.15 * std_vy.max())
    right.set_ylabel(r"STD($\tilde v_y$)  [d / t$_i$]", color="0.35")
    right.tick_params(axis="y", colors="0.35")
    ax.set_zorder(right.get_zorder() + 1)  # the curves above the grey fill
    ax.patch.set_visible(False)

    plot_signed_log(ax, x, q_conv, COLORS["q_conv"], r"$q_{conv}$")
    # Eq. (3) leaves out Eq. (1)'s G y v~_y term: y and v~_y are independent on average only,
    # so a snapshot's sum is not 0 (the difference between the two red curves)
    plot_signed_log(
        ax, x, field(case, "q_conv_eq3", tau), COLORS["q_conv_eq3"], r"$q_{conv}$ Eq. (3)", lw=0.8
    )
    ax.plot(x, q_cond, "-", color=COLORS["q_cond"], lw=1.2, label=r"$q_{cond}$")
    ax.plot(
        x,
        std_theta,
        "-",
        color=COLORS["std_theta"],
        lw=1.2,
        label=r"STD($\tilde T$)  [$\nabla T_0$ d]",
    )
    h = heat_entry(case, tau)
    # the average of summary.json: the best estimate (Eq. 3 on the transients) where it has it
    key, window = (
        ("q_conv_eq3_transients", "strain_avg_transients")
        if h is not None and "q_conv_eq3_transients" in h
        else ("q_conv", "strain_avg")
    )
    if h is not None and h[key] > 0:
        lo, hi = (s - case["start"] for s in h[window])
        ax.hlines(
            h[key],
            lo,
            hi,
            colors=COLORS["q_conv"],
            linestyles="--",
            lw=0.9,
            label=r"$\langle q_{conv}\rangle$ = " + f"{h[key]:.3g}",
        )
    ax.set_yscale("log")
    ax.set_ylim(*log_limits(q_conv, q_cond, std_theta))
    ax.set_ylabel(r"flux / $q_s$,  STD($\tilde T$)")
    ax.text(
        0.01,
        0.95,
        f"({letter})  " + r"$\tau$" + f" = {tau:g}",
        transform=ax.transAxes,
        va="top",
        fontsize=11,
        fontweight="bold",
        bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.5),
    )
    return right


def plot(case, taus, png, key):
    fig, axes = plt.subplots(
        len(taus), 1, figsize=(8, 2.9 * len(taus) + 0.8), sharex=True, dpi=120, squeeze=False
    )
    axes = axes[:, 0]
    right = None
    for n, (ax, tau) in enumerate(zip(axes, taus)):
        right = draw_panel(ax, case, tau, "abcdefgh"[n])
        ax.grid(True, which="major", alpha=0.25)
    axes[-1].set_xlabel(r"shear strain $\gamma$ since heat started")
    axes[-1].set_xlim(0, case["x"][-1])
    # one legend for all panels: the same curves in each
    handles, labels = [], []
    for a in (axes[0], right):
        h, lab = a.get_legend_handles_labels()
        handles += h
        labels += lab
    keep = [
        (h, l)
        for h, l in zip(handles, labels)
        if not l.startswith(r"$\langle") and "Eq. (3) (where" not in l
    ]
    axes[0].legend(
        *zip(*keep),
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        ncol=3,
        fontsize=8,
        frameon=False,
    )
    s = case["summary"]
    every = np.median(np.diff(case["x"])) if len(case["x"]) > 1 else float("nan")
    title = (
        f"Fig. 3: transients at I = {s['I']:g}  (N = {s['N']}, kappa = {s['kappa']:g}, "
        f"torques {s.get('torques', 'none')})\n{short_name(s, case['taus'])}"
    )
    if case["source"] != "transients.dat":
        title += (
            f"\nno transients.dat in this case: snapshots every {every:.2g} strain "
            "from fluxes.dat (= fluxes.tsv), spikes under-resolved"
        )
    else:
        title += (
            f"\nfrom transients.dat, a row every {every:.2g} strain; dashed: the average of Eq. (3)"
        )
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    save(fig, png, key)


# --- command line ------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="python3 -m dryconv fig3", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--case", help="case folder (default: the I = 1e-2 heat case with most tau)")
    ap.add_argument("--tau", type=float, nargs="+", help="thermal numbers of the panels")
    ap.add_argument(
        "--cases-dir",
        nargs="+",
        default=[CASES],
        help="folder(s) holding the case folders, searched without --case",
    )
    ap.add_argument("--out", default=FIGURES, help="where fig3.png goes")
    ap.add_argument("--force", action="store_true", help="redraw an up-to-date picture too")
    args = ap.parse_args(argv)
    case_dir = args.case or paper_case(args.cases_dir)
    if case_dir is None:
        print(
            f"fig3_transients: no finished heat case at I = {PAPER_I:g} under "
            f"{', '.join(args.cases_dir)}; run `make case I=1e-2 tau=\"1 100 1e4\"` or "
            "give --case",
            file=sys.stderr,
        )
        return 1
    if not os.path.exists(os.path.join(case_dir, "summary.json")):
        print(
            f"fig3_transients: {case_dir} is not a finished case (no summary.json)", file=sys.stderr
        )
        return 1
    params = read_json(case_dir, "params.json")
    if not params.get("tau"):
        print(f"fig3_transients: {case_dir} ran no heat (no tau)", file=sys.stderr)
        return 1
    try:
        taus = chosen_taus(params["tau"], args.tau)
    except ValueError as err:
        print(f"fig3_transients: {err}", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    png = os.path.join(args.out, "fig3.png")
    inputs = [
        data_file(case_dir),
        os.path.join(case_dir, "params.json"),
        os.path.join(case_dir, "summary.json"),
    ] + SOURCES
    key = f"{os.path.abspath(case_dir)} tau={','.join(f'{t:g}' for t in taus)}"
    if not args.force and up_to_date(png, inputs, key):
        print(f"fig3_transients: {png} is up to date, skipped")
        return 0
    case = load(case_dir)
    plot(case, taus, png, key)
    print(
        f"fig3_transients: wrote {png} ({case['name']}, tau {', '.join(f'{t:g}' for t in taus)}"
        f", {len(case['x'])} rows of {case['source']})"
    )
    return 0
