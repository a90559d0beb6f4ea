"""The random dilute packing a case starts from, as a LIGGGHTS data file.

Grains sit on randomly chosen sites of a simple cubic lattice whose spacing exceeds the largest
diameter, each shifted at random within the room it has, so no two overlap. Diameters are
uniform in [1 - p, 1 + p] (units of d). The box is triclinic with zero tilt, so that the sheared
run needs no change of box style. Fixed seed: the same inputs give the same file.
"""

import math

import numpy as np

# The lattice spacing is this much larger than the largest grain.
SPACING_MARGIN = 1.05


def dilute_packing(grains, width, polydispersity, seed):
    """Positions (n, 3), diameters (n,) and box lengths (Lx, Ly, Lz) of a dilute packing.

    Lx = Lz = width; Ly grows to hold all grains.
    """
    rng = np.random.default_rng(seed)
    diameters = rng.uniform(1.0 - polydispersity, 1.0 + polydispersity, grains)
    spacing_min = SPACING_MARGIN * (1.0 + polydispersity)
    across = max(1, int(math.floor(width / spacing_min)))
    spacing = width / across
    layers = int(math.ceil(grains / across**2))
    sites = np.array(
        [(i, j, k) for j in range(layers) for i in range(across) for k in range(across)],
        dtype=float,
    )
    chosen = rng.choice(len(sites), size=grains, replace=False)
    centres = (sites[chosen] + 0.5) * spacing
    room = 0.5 * (spacing - diameters)[:, None]
    positions = centres + rng.uniform(-1.0, 1.0, (grains, 3)) * room
    box = (width, layers * spacing, width)
    return positions, diameters, box


def write_data_file(path, positions, diameters, box, density):
    """LIGGGHTS data file, atom_style granular: id type diameter density x y z."""
    lx, ly, lz = box
    with open(path, "w") as out:
        out.write("dryconv dilute packing\n\n")
        out.write(f"{len(diameters)} atoms\n1 atom types\n\n")
        out.write(f"0 {lx:.12g} xlo xhi\n0 {ly:.12g} ylo yhi\n0 {lz:.12g} zlo zhi\n")
        out.write("0 0 0 xy xz yz\n\nAtoms\n\n")
        for n, (pos, diam) in enumerate(zip(positions, diameters), start=1):
            out.write(
                f"{n} 1 {diam:.12g} {density:.12g} {pos[0]:.12g} {pos[1]:.12g} " f"{pos[2]:.12g}\n"
            )
