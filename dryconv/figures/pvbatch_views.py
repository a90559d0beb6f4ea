"""Figs. 1(b), 1(c) and 4(a) of Rognon & Einav, PRL 105, 218301 (2010), rendered by ParaView
from a case's <case>/paraview/ files (python3 -m dryconv paraview-export writes them).

A script for pvbatch (ParaView's Python), not a module of the package's layers: it imports
paraview.simple only (no numpy, no dryconv). Run headless under xvfb-run, e.g.
    xvfb-run -a -s "-screen 0 1600x1200x24" pvbatch dryconv/figures/pvbatch_views.py CASE_DIR \
        --out DIR [--tau 1 100] [--strain S] [--slab 2.5] [--prefix NAME]
(`make paraview CASE=...` and `python3 -m dryconv paraview CASE_DIR` do that). It writes
  NAME_fig1b_contacts.png  the contact network of a slab |z - z_mid| < slab/2 d (both grains'
                           centres in it), tubes of radius proportional to the normal force,
  NAME_fig1c_velocity.png  arrows of the velocity fluctuation (v~x, v~y) of the slab's grains,
  NAME_fig4a_cooler.png    for two thermal numbers: the slab's grains cooler than the mean
                           (T_minus_mean < 0) coloured by theta, the others' v~ as grey arrows,
  NAME.pvsm                the ParaView state of the three pictures (one layout each),
all seen along z (shear along x, gradient along y) at the dump nearest to the strain asked
(default: the last).
"""

import argparse
import json
import math
import os
import sys

from paraview import servermanager
from paraview.simple import (
    AssignViewToLayout,
    Calculator,
    CellDatatoPointData,
    ColorBy,
    CreateLayout,
    CreateView,
    ExtractSurface,
    GetColorTransferFunction,
    GetParaViewVersion,
    GetScalarBar,
    Glyph,
    OpenDataFile,
    Render,
    SaveScreenshot,
    SaveState,
    Show,
    Text,
    Threshold,
    Tube,
)

SLAB = 2.5  # slab thickness in mean diameters, as dryconv/figures/fig_vtk_views.py
FORCE_RADIUS = 0.04  # tube radius, in d, of a contact carrying the mean normal force
ARROW_RMS = 0.8  # arrow length, in d, of the rms velocity fluctuation
WIDTH = 1600  # picture width in pixels; the height follows the cell's shape
COOLER_WIDTH = 1200  # the same for Fig. 4(a), two views side by side
BLACK, GREY = [0.0, 0.0, 0.0], [0.55, 0.55, 0.55]


def series(folder, kind):
    path = os.path.join(folder, f"{kind}.vtk.series")
    with open(path) as f:
        files = json.load(f)["files"]
    return path, [entry["time"] for entry in files]


def array_values(source, name):
    """The values of point array `name` of `source` (fetched to this process)."""
    data = servermanager.Fetch(source)
    array = data.GetPointData().GetArray(name)
    return [array.GetTuple(k) for k in range(array.GetNumberOfTuples())]


def make_view(size, bounds, layout=None, cell=0):
    """A white render view looking down z at the cell, parallel projection."""
    view = CreateView("RenderView")
    view.ViewSize = size
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    if layout is not None:
        AssignViewToLayout(view=view, layout=layout, hint=cell)
    return view


def look_down_z(view, bounds):
    """The camera on the cell, along -z, parallel projection: set last (the first Show of a
    view resets it)."""
    size = view.ViewSize
    view.CameraParallelProjection = 1
    cx, cy, cz = [(bounds[2 * k] + bounds[2 * k + 1]) / 2 for k in range(3)]
    # the cell in 80 % of the height and 90 % of the width, shifted down: the title is above
    scale = max(0.62 * (bounds[3] - bounds[2]), 0.56 * (bounds[1] - bounds[0]) * size[1] / size[0])
    cy += 0.1 * scale
    view.CameraFocalPoint = [cx, cy, cz]
    view.CameraPosition = [cx, cy, cz + 10 * (bounds[5] - bounds[4] + 1)]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelScale = scale


def show_cell(cell, view):
    shown = Show(cell, view)
    shown.SetRepresentationType("Wireframe")
    shown.AmbientColor = shown.DiffuseColor = [0.3, 0.3, 0.3]
    shown.LineWidth = 1.5
    shown.ColorArrayName = ["POINTS", ""]


def title(view, text):
    label = Text(Text=text)
    shown = Show(label, view)
    shown.Color = BLACK
    shown.FontSize = 15
    shown.WindowLocation = "Upper Center"
    return label


def solid(shown, color):
    shown.ColorArrayName = ["POINTS", ""]
    shown.AmbientColor = shown.DiffuseColor = color


def threshold(source, array, method, lower=0.0, upper=0.0):
    """Threshold of a point array, its properties set one by one (given to the constructor,
    ParaView 5.11 resets Scalars to the input's active array)."""
    out = Threshold(Input=source)
    out.Scalars = ["POINTS", array]
    out.ThresholdMethod = method
    out.LowerThreshold, out.UpperThreshold = lower, upper
    return out


def slab(source, z_mid, half):
    """The part of `source` whose points lie within half of z_mid."""
    z = Calculator(Input=source, ResultArrayName="z", Function="coordsZ")
    return threshold(z, "z", "Between", z_mid - half, z_mid + half)


def arrows(grains, scale):
    """Glyph arrows of (v~x, v~y), every point ('All Points': the default draws a subset)."""
    planar = Calculator(
        Input=grains,
        ResultArrayName="v_fluct_xy",
        Function="velocity_fluctuation_X*iHat+velocity_fluctuation_Y*jHat",
    )
    glyph = Glyph(Input=planar, GlyphType="Arrow")
    glyph.OrientationArray = ["POINTS", "v_fluct_xy"]
    glyph.ScaleArray = ["POINTS", "v_fluct_xy"]
    glyph.ScaleFactor = scale
    glyph.GlyphMode = "All Points"
    glyph.GlyphType.TipRadius = 0.1
    glyph.GlyphType.ShaftRadius = 0.03
    return glyph


def render_all(args):
    print(
        "paraview views: ParaView %s.%s.%s"
        % (
            GetParaViewVersion().major,
            GetParaViewVersion().minor,
            servermanager.vtkSMProxyManager.GetVersionPatch(),
        )
    )
    folder = os.path.join(args.case, "paraview")
    name = args.prefix or os.path.basename(os.path.normpath(args.case))
    grains_path, times = series(folder, "grains")
    contacts_path, _ = series(folder, "contacts")
    cell_path, _ = series(folder, "cell")
    time = times[-1] if args.strain is None else min(times, key=lambda t: abs(t - args.strain))
    grains, contacts, cell = (OpenDataFile(p) for p in (grains_path, contacts_path, cell_path))
    for source in (grains, contacts, cell):
        source.UpdatePipeline(time)
    bounds = cell.GetDataInformation().GetBounds()
    size = [WIDTH, int(WIDTH * (bounds[3] - bounds[2]) / (bounds[1] - bounds[0]) * 1.12)]
    diameters = [v[0] for v in array_values(grains, "diameter")]
    d = sum(diameters) / len(diameters)
    fluct = array_values(grains, "velocity_fluctuation")
    rms = math.sqrt(sum(v[0] ** 2 + v[1] ** 2 for v in fluct) / len(fluct))
    z_mid, half = 0.5 * (bounds[4] + bounds[5]), 0.5 * args.slab * d
    where = (
        f"shear strain {time:.2f}; slab of {args.slab:g} d around z_mid; "
        "shear along x, gradient along y"
    )
    layouts = []

    # Fig. 1(b): the contact network, tubes by normal force
    layout = CreateLayout("Fig. 1(b) contacts")
    view = make_view(size, bounds, layout)
    # point arrays first (the Calculator's coordsZ needs some); Threshold gives an unstructured
    # grid, Tube wants polygonal data
    net = ExtractSurface(Input=slab(CellDatatoPointData(Input=contacts), z_mid, half))
    # 'By Absolute Scalar' makes the radius the scalar itself
    radius = Calculator(
        Input=net,
        ResultArrayName="tube_radius",
        Function=f"{FORCE_RADIUS * d:.6g}*normal_force_rel",
    )
    tubes = Tube(Input=radius)
    tubes.Scalars = ["POINTS", "tube_radius"]
    tubes.VaryRadius = "By Absolute Scalar"
    tubes.NumberofSides = 10
    solid(Show(tubes, view), BLACK)
    show_cell(cell, view)
    title(
        view, f"Fig. 1(b): contact network, tube radius {FORCE_RADIUS:g} d x f_n / <f_n>\n" + where
    )
    layouts.append((layout, [view], f"{name}_fig1b_contacts.png", size))

    # Fig. 1(c): arrows of the velocity fluctuation
    layout = CreateLayout("Fig. 1(c) velocity")
    view = make_view(size, bounds, layout)
    in_slab = slab(grains, z_mid, half)
    solid(Show(arrows(in_slab, ARROW_RMS * d / rms), view), BLACK)
    show_cell(cell, view)
    title(
        view,
        "Fig. 1(c): velocity fluctuation (v_x - gammadot (y - y_c), v_y), arrow "
        f"{ARROW_RMS:g} d = rms {rms:.3g}\n" + where,
    )
    layouts.append((layout, [view], f"{name}_fig1c_velocity.png", size))

    # Fig. 4(a): the grains cooler than the mean, two thermal numbers side by side
    if args.tau_tags:
        layouts.append(cooler_layout(args, name, grains, in_slab, cell, bounds, size, d, rms, time))
    save(args, name, layouts, time, bounds)


def cooler_layout(args, name, grains, in_slab, cell, bounds, size, d, rms, time):
    """Fig. 4(a): for each of two thermal numbers, the slab's grains with T < <T>, side by
    side at COOLER_WIDTH (the shaded spheres make large PNGs), room for the colour bars below."""
    half = [COOLER_WIDTH // 2, int(COOLER_WIDTH / 2 * size[1] / size[0] * 1.4)]
    size = [2 * half[0], half[1]]
    layout = CreateLayout("Fig. 4(a) cooler grains")
    layout.SplitHorizontal(0, 0.5)
    views = []
    for cell_index, tag in zip((1, 2), args.tau_tags):
        view = make_view(half, bounds, layout, cell_index)
        views.append(view)
        cold = threshold(in_slab, f"T_minus_mean_tau{tag}", "Below Lower Threshold")
        spheres = Glyph(Input=cold, GlyphType="Sphere")
        spheres.ScaleArray = ["POINTS", "diameter"]
        spheres.ScaleFactor = 1.0  # the sphere glyph's diameter is 1
        spheres.OrientationArray = ["POINTS", "No orientation array"]
        spheres.GlyphMode = "All Points"
        spheres.GlyphType.ThetaResolution = spheres.GlyphType.PhiResolution = 10
        shown = Show(spheres, view)
        # unlit: each grain one flat disc of its colour, as the paper draws them (and a PNG of
        # a third of the size of shaded spheres)
        shown.Ambient, shown.Diffuse = 1.0, 0.0
        theta = f"theta_tau{tag}"
        ColorBy(shown, ("POINTS", theta))
        lut = GetColorTransferFunction(theta)
        lut.ApplyPreset("Cool to Warm", True)
        values = [v[0] for v in array_values(grains, theta)]
        mean = sum(values) / len(values)
        limit = 2.5 * math.sqrt(sum((v - mean) ** 2 for v in values) / len(values)) or 1.0
        lut.RescaleTransferFunction(-limit, limit)
        lut.AutomaticRescaleRangeMode = "Never"
        bar = GetScalarBar(lut, view)
        bar.Title, bar.ComponentTitle = f"theta (G d), tau = {tag.replace('p', '.')}", ""
        bar.TitleColor = bar.LabelColor = BLACK
        bar.Orientation = "Horizontal"
        bar.WindowLocation = "Lower Center"
        shown.SetScalarBarVisibility(view, True)
        warm = threshold(in_slab, f"T_minus_mean_tau{tag}", "Above Upper Threshold")
        solid(Show(arrows(warm, ARROW_RMS * d / rms), view), GREY)
        show_cell(cell, view)
        title(
            view,
            f"Fig. 4(a): tau = {tag.replace('p', '.')}, grains with T < <T>,\n"
            f"coloured by theta; grey: v~ of the others; strain {time:.2f}",
        )
    return layout, views, f"{name}_fig4a_cooler.png", size


def save(args, name, layouts, time, bounds):
    os.makedirs(args.out, exist_ok=True)
    for layout, views, png, pixels in layouts:
        for view in views:
            view.ViewTime = time
            Render(view)
            look_down_z(view, bounds)
            Render(view)
        path = os.path.join(args.out, png)
        SaveScreenshot(path, layout, ImageResolution=pixels, CompressionLevel="9")
        print(f"paraview views: wrote {path}")
    state = os.path.join(args.out, f"{name}.pvsm")
    SaveState(state)
    print(f"paraview views: wrote {state}")


def tau_tags(folder, wanted):
    """The TAG of theta_tau<TAG> nearest (in log) to each wanted tau, among the case's arrays."""
    with open(os.path.join(folder, "grains.vtk.series")) as f:
        first = json.load(f)["files"][-1]["name"]
    with open(os.path.join(folder, first)) as f:
        tags = [
            line.split()[1][len("theta_tau") :]
            for line in f
            if line.startswith("SCALARS theta_tau")
        ]
    if not tags:
        return []

    def value(tag):  # the inverse of dryconv's tau_tag: 0p01 -> 0.01, 1e06 -> 1e6
        return float(tag.replace("p", ".").replace("m", "-"))

    return [min(tags, key=lambda t: abs(math.log(value(t) / w))) for w in wanted]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case", help="the case folder (with paraview/ in it)")
    ap.add_argument("--out", required=True, help="folder of the PNGs and the state file")
    ap.add_argument(
        "--tau",
        type=float,
        nargs=2,
        default=[1.0, 100.0],
        help="the two thermal numbers of Fig. 4(a) (the nearest the case has)",
    )
    ap.add_argument("--strain", type=float, help="shear strain (default: the last dump)")
    ap.add_argument("--slab", type=float, default=SLAB, help="slab thickness in d")
    ap.add_argument("--prefix", help="file name prefix (default: the case folder's name)")
    args = ap.parse_args(argv)
    args.tau_tags = tau_tags(os.path.join(args.case, "paraview"), args.tau)
    if not args.tau_tags:
        print(
            f"paraview views: {args.case}: no theta_tau arrays (a case without heat): "
            "no Fig. 4(a)",
            file=sys.stderr,
        )
    render_all(args)
    return 0


if __name__ == "__main__":
    status = main()
    # Everything is written: leave without ParaView 5.11's teardown, which under Xvfb ends in
    # "X Error of failed request: GLXBadContext" and exit status 1 once several views exist
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
