"""A reader of legacy ASCII VTK files, as LIGGGHTS writes them (no VTK/ParaView modules needed).

Covers what our dumps hold (cases/templates/*.in): DATASET POLYDATA or UNSTRUCTURED_GRID, POINTS,
the cell lists VERTICES/LINES/POLYGONS/TRIANGLE_STRIPS/CELLS in both layouts (file version 5.x:
OFFSETS + CONNECTIVITY; up to 4.2: a point count before each cell), CELL_TYPES, and POINT_DATA /
CELL_DATA attributes as FIELD arrays, SCALARS (+ LOOKUP_TABLE), VECTORS, NORMALS, TENSORS,
COLOR_SCALARS and TEXTURE_COORDINATES. METADATA blocks are skipped. Format: "The VTK User's
Guide", 11th ed., Kitware (2010), section "VTK File Formats", and vtkDataReader for version 5.1.

    data = read("post/grains_1000.vtk")
    data.points                      # (n, 3) floats
    data.point_data["radius"]        # (n,) or (n, ncomp) array per attribute
    data.cells["LINES"]              # list of point-index arrays, one per cell

LIGGGHTS packs consecutive dump columns into one FIELD array: `v` (3 components) is vx vy vz,
`f_heat_theta[1-3]` is f_heat_theta[1..3]; `columns` undoes that.
"""

import re

import numpy as np

CELL_SECTIONS = ("VERTICES", "LINES", "POLYGONS", "TRIANGLE_STRIPS", "CELLS")
INT_TYPES = ("bit", "char", "unsigned_char", "short", "unsigned_short", "int", "unsigned_int",
             "long", "unsigned_long", "vtkidtype", "vtktypeint64", "vtktypeint32")


class VtkData:
    def __init__(self):
        self.version = ""
        self.title = ""
        self.dataset = ""
        self.points = np.zeros((0, 3))
        self.cells = {}            # section name -> list of index arrays
        self.cell_types = None
        self.point_data = {}
        self.cell_data = {}


class _Lines:
    """The file's lines with a cursor; numbers are taken across line breaks, as VTK allows."""

    def __init__(self, text):
        self.lines = text.splitlines()
        self.i = 0

    def next_words(self):
        """The words of the next non-blank line, or None at the end of the file."""
        while self.i < len(self.lines):
            words = self.lines[self.i].split()
            self.i += 1
            if words:
                return words
        return None

    def peek_words(self):
        i = self.i
        words = self.next_words()
        self.i = i
        return words

    def numbers(self, count, dtype=float):
        chunk, found = [], 0
        while found < count:
            if self.i >= len(self.lines):
                raise ValueError(f"end of file: {count} values expected, {found} found")
            line = self.lines[self.i]
            self.i += 1
            found += len(line.split())
            chunk.append(line)
        values = " ".join(chunk).split()
        if len(values) != count:  # a block must end at the end of a line
            raise ValueError(f"line {self.i}: {count} values expected, {len(values)} found")
        return np.array(values, dtype=float).astype(dtype, copy=False)

    def skip_metadata(self):
        """METADATA (file version 5.x) runs to the next blank line."""
        if (self.peek_words() or [""])[0] == "METADATA":
            self.next_words()
            while self.i < len(self.lines) and self.lines[self.i].strip():
                self.i += 1


def _dtype(vtk_type):
    return int if vtk_type.lower() in INT_TYPES else float


def _shaped(values, ncomp):
    return values if ncomp == 1 else values.reshape(-1, ncomp)


def _cells(lines, first, second):
    """One cell list: ("KEY first second" already read) -> list of index arrays."""
    if (lines.peek_words() or [""])[0] == "OFFSETS":          # version 5.x
        lines.next_words()
        offsets = lines.numbers(first, int)
        if lines.next_words()[0] != "CONNECTIVITY":
            raise ValueError(f"line {lines.i}: CONNECTIVITY expected after OFFSETS")
        conn = lines.numbers(second, int)
        return [conn[a:b] for a, b in zip(offsets[:-1], offsets[1:])]
    flat = lines.numbers(second, int)                          # up to 4.2: n i1 ... in
    cells, k = [], 0
    for _ in range(first):
        n = flat[k]
        cells.append(flat[k + 1:k + 1 + n])
        k += n + 1
    if k != len(flat):
        raise ValueError(f"line {lines.i}: cell sizes do not add up to {second}")
    return cells


def _attribute(lines, words, count, target):
    """One attribute (or FIELD) of POINT_DATA/CELL_DATA, its header `words` already read."""
    key = words[0]
    if key == "FIELD":
        for _ in range(int(words[2])):
            name, ncomp, ntuples, vtk_type = lines.next_words()[:4]
            ncomp, ntuples = int(ncomp), int(ntuples)
            target[name] = _shaped(lines.numbers(ncomp * ntuples, _dtype(vtk_type)), ncomp)
            lines.skip_metadata()
    elif key == "SCALARS":
        ncomp = int(words[3]) if len(words) > 3 else 1
        if (lines.peek_words() or [""])[0] == "LOOKUP_TABLE":
            lines.next_words()
        target[words[1]] = _shaped(lines.numbers(ncomp * count, _dtype(words[2])), ncomp)
    elif key in ("VECTORS", "NORMALS", "TENSORS"):
        ncomp = 9 if key == "TENSORS" else 3
        target[words[1]] = _shaped(lines.numbers(ncomp * count, _dtype(words[2])), ncomp)
        if key == "TENSORS":
            target[words[1]] = target[words[1]].reshape(-1, 3, 3)
    elif key == "COLOR_SCALARS":
        ncomp = int(words[2])
        target[words[1]] = _shaped(lines.numbers(ncomp * count), ncomp)
    elif key == "TEXTURE_COORDINATES":
        ncomp = int(words[2])
        target[words[1]] = _shaped(lines.numbers(ncomp * count, _dtype(words[3])), ncomp)
    elif key == "LOOKUP_TABLE":                                # a table of its own: skip it
        lines.numbers(4 * int(words[2]))
    else:
        return False
    lines.skip_metadata()
    return True


def parse(text):
    """A VtkData from the text of a legacy ASCII VTK file."""
    lines = _Lines(text)
    head = lines.lines[:3]
    if len(head) < 3 or not head[0].startswith("# vtk DataFile Version"):
        raise ValueError("not a legacy VTK file (no '# vtk DataFile Version' line)")
    if head[2].strip().upper() != "ASCII":
        raise ValueError(f"only ASCII VTK files are read, not {head[2].strip()}")
    data = VtkData()
    data.version, data.title = head[0].split()[-1], head[1].strip()
    lines.i = 3
    target, count = None, 0
    while (words := lines.next_words()) is not None:
        key = words[0]
        if key == "DATASET":
            data.dataset = words[1]
        elif key == "POINTS":
            data.points = lines.numbers(3 * int(words[1])).reshape(-1, 3)
        elif key in CELL_SECTIONS:
            data.cells[key] = _cells(lines, int(words[1]), int(words[2]))
        elif key == "CELL_TYPES":
            data.cell_types = lines.numbers(int(words[1]), int)
        elif key in ("POINT_DATA", "CELL_DATA"):
            target = data.point_data if key == "POINT_DATA" else data.cell_data
            count = int(words[1])
        elif key == "METADATA":
            lines.i -= 1
            lines.skip_metadata()
        elif target is None or not _attribute(lines, words, count, target):
            raise ValueError(f"line {lines.i}: unexpected '{' '.join(words)}'")
    return data


def read(path):
    with open(path) as f:
        return parse(f.read())


_GROUP = re.compile(r"^(.*)\[(\d+)-(\d+)\]$")


def columns(arrays, vector_names=("v", "f", "omega", "tq")):
    """The dump columns behind LIGGGHTS' packed arrays: `v` (3 components) -> vx, vy, vz;
    `name[a-b]` (b - a + 1 components) -> name[a] ... name[b]; other arrays as they are."""
    out = {}
    for name, values in arrays.items():
        group = _GROUP.match(name)
        if group and values.ndim == 2:
            first = int(group.group(2))
            for k in range(values.shape[1]):
                out[f"{group.group(1)}[{first + k}]"] = values[:, k]
        elif name in vector_names and values.ndim == 2 and values.shape[1] == 3:
            for k, axis in enumerate("xyz"):
                out[name + axis] = values[:, k]
        else:
            out[name] = values
    return out
