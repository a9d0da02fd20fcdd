"""Text of the one-element base decks: a unit cube of C3D8H, the three symmetry planes held,
the top face driven in 3 (uniaxial tension/compression with free lateral faces), exactly the
test the truth models of truth.py integrate. `tread diagnose` and `tread calibrate` run it
with the material-point driver (docs/point.md); `tread run` runs it as FE.
"""

NODES = """*NODE, NSET=ALL
1, 0., 0., 0.
2, 1., 0., 0.
3, 1., 1., 0.
4, 0., 1., 0.
5, 0., 0., 1.
6, 1., 0., 1.
7, 1., 1., 1.
8, 0., 1., 1.
*ELEMENT, TYPE=C3D8H, ELSET=CUBE
1, 1, 2, 3, 4, 5, 6, 7, 8
*NSET, NSET=BOTTOM
1, 2, 3, 4
*NSET, NSET=TOP
5, 6, 7, 8
*NSET, NSET=TIP
7
*NSET, NSET=XMIN
1, 4, 5, 8
*NSET, NSET=YMIN
1, 2, 5, 6
"""

UNITS = """** Units: N, mm, s, tonne, MPa (like decks/paper/unit_cube/).
** One C3D8H element, edge 1 mm; the three symmetry planes keep the stress uniaxial and the
** lateral faces free, so RF3@TOP [N] is the nominal stress in MPa and U3@TIP [mm] the
** nominal strain. D1 = 1e-5 1/MPa (K/mu = 2e5) stands for the incompressible truth model:
** its effect on the force is below 1e-5 of the peak. D1 is written as a number, not a
** *PARAMETER, so that diagnosis does not fit it."""


def box_nodes(lx, ly, lz):
    """The NODES block for an lx x ly x lz box (mm) instead of the unit cube."""
    text = NODES
    coords = {
        "1, 0., 0., 0.": (0, 0, 0), "2, 1., 0., 0.": (lx, 0, 0), "3, 1., 1., 0.": (lx, ly, 0),
        "4, 0., 1., 0.": (0, ly, 0), "5, 0., 0., 1.": (0, 0, lz), "6, 1., 0., 1.": (lx, 0, lz),
        "7, 1., 1., 1.": (lx, ly, lz), "8, 0., 1., 1.": (0, ly, lz),
    }
    for old, (x, y, z) in coords.items():
        text = text.replace(old, f"{old.split(',')[0]}, {x:.7g}, {y:.7g}, {z:.7g}")
    return text


def deck(title, notes, parameters, material_lines, amplitude_lines, step_lines, magnitude,
         nodes=NODES, units=UNITS):
    """Assemble a base deck. `parameters`: list of (name, expression text, comment)."""
    out = ["*HEADING", title]
    out += [f"** {n}" if n else "**" for n in notes]
    out.append(units)
    out.append("*PARAMETER")
    for name, expr, comment in parameters:
        if comment:
            out.append(f"** {comment}")
        out.append(f"{name} = {expr}")
    out.append(nodes.rstrip())
    out.append("*MATERIAL, NAME=RUBBER")
    out += material_lines
    out.append("*SOLID SECTION, ELSET=CUBE, MATERIAL=RUBBER")
    out += amplitude_lines
    out += ["*BOUNDARY", "XMIN, 1, 1", "YMIN, 2, 2", "BOTTOM, 3, 3"]
    out.append("*STEP, NAME=TEST, NLGEOM, INC=1000000")
    out += step_lines
    out += ["*BOUNDARY, AMPLITUDE=PULL", f"TOP, 3, 3, {magnitude}"]
    out += [
        "*OUTPUT, HISTORY, FREQUENCY=1",
        "*NODE OUTPUT, NSET=TOP",
        "RF3",
        "*NODE OUTPUT, NSET=TIP",
        "U3",
        "*END STEP",
    ]
    return "\n".join(out) + "\n"
