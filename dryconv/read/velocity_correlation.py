"""The spatial correlation of the velocity fluctuation in the shear plane, C(r) =
<v~_i . v~_j>_{|r_ij| = r} / <|v~|^2>, v~ = (v_x - gammadot (y - y_c), v_y), from a case's
grain dumps (post/grains_<step>.vtk; pairs by the Lees-Edwards minimum image), and its
correlation length: the integral of C up to its first zero. This is the size of the vortices
of Kharel & Rognon, PRL 119, 178001 (2017), who find l ~ d I^(-1/2), bounded by the cell."""

import numpy as np

from dryconv.read import dumps

REFERENCES = 500  # grains each dump's pairs are taken from (all others as partners)
DUMPS = 4  # the last dumps of a case averaged over (its steady state)
BIN = 0.25  # in d


def correlation(pos, v, box, rng, bins):
    """Sums of v_i . v_j and pair counts per distance bin, for a sample of reference grains."""
    refs = rng.choice(len(pos), size=min(REFERENCES, len(pos)), replace=False)
    dots, counts = np.zeros(len(bins) - 1), np.zeros(len(bins) - 1)
    for chunk in np.array_split(refs, max(1, len(refs) // 100)):
        sep = np.concatenate([box.minimum_image(pos - pos[i]) for i in chunk])
        r = np.linalg.norm(sep, axis=1)
        dot = np.concatenate([v @ v[i] for i in chunk])
        keep = r > 1e-9
        dots += np.histogram(r[keep], bins, weights=dot[keep])[0]
        counts += np.histogram(r[keep], bins)[0]
    return dots, counts


def case_correlation(case_dir, seed=1):
    """(bin centres, C(r), correlation length) over the last DUMPS grain dumps of a case, or
    None."""
    steps = dumps.dump_steps(case_dir)[-DUMPS:]
    if not steps:
        return None
    rng = np.random.default_rng(seed)
    total_dots = total_counts = None
    square, count = 0.0, 0
    for step in steps:
        grains, cols, box = dumps.read_grains(case_dir, step)
        v = np.column_stack([dumps.column(cols, "v_vfx", "vfx"), dumps.column(cols, "vy")])
        half = 0.5 * min(box.lx, box.ly, box.lz)
        bins = np.arange(0.0, half + BIN, BIN)
        dots, counts = correlation(grains.points, v, box, rng, bins)
        if total_dots is None:
            total_dots, total_counts = dots, counts
        else:
            n = min(len(dots), len(total_dots))
            total_dots, total_counts = total_dots[:n] + dots[:n], total_counts[:n] + counts[:n]
        square += float((v**2).sum())
        count += len(v)
    centres = 0.5 * (bins[:-1] + bins[1:])[: len(total_dots)]
    c = np.where(total_counts > 0, total_dots / np.maximum(total_counts, 1), np.nan) / (
        square / count
    )
    first_zero = int(np.argmax(c <= 0.0)) if (c <= 0.0).any() else len(c)
    length = float(np.nansum(c[:first_zero]) * BIN)
    return centres, c, length
