"""Plot one run file with the reading API: shear stress and vertical displacement against
shear strain, and the member spheres of the last snapshot seen from the side.

    python examples/plot_run.py results/runs/campaign/C/100kPa/seed1.nc run.png

Only rockshear's reading API, xarray and matplotlib: no engine, no workflow.
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

import rockshear  # noqa: E402


def plot_run(path):
    run = rockshear.open_run(path)
    figure, (stress, vertical, side) = plt.subplots(1, 3, figsize=(13, 4), layout="constrained")
    strain = 100 * run["shear_strain"]
    stress.plot(strain, run["shear_stress"] / 1e3, color="0.2")
    stress.set(xlabel="shear strain (%)", ylabel="shear stress (kPa)")
    vertical.plot(strain, run["vertical_displacement"] * 1e3, color="0.2")
    vertical.set(xlabel="shear strain (%)", ylabel="vertical displacement (mm)")
    # the record nearest 5 % strain, picked by its coordinate
    near = run.sel(shear_strain=0.05, method="nearest")
    stress.plot(100 * near["shear_strain"], near["shear_stress"] / 1e3, "o", color="tab:blue")
    spheres = rockshear.snapshot_spheres(run, snapshot=-1)
    centre = spheres["centre"].values
    # circles in data units (m), so each sphere shows at its size
    circles = PatchCollection(
        [
            Circle((y, z), r)
            for y, z, r in zip(centre[:, 1], centre[:, 2], spheres["radius"].values, strict=True)
        ],
        cmap="cividis",
        edgecolors="none",
        alpha=0.8,
    )
    circles.set_array(spheres["layer"].values)
    side.add_collection(circles)
    side.autoscale_view()
    side.set(
        xlabel="y (m)",
        ylabel="z (m)",
        aspect="equal",
        title=f"spheres at {100 * spheres.attrs['shear_strain']:.1f} % (colour: layer)",
    )
    figure.suptitle(run.attrs["title"])
    return figure


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="a run file (results/runs/.../seedN.nc)")
    parser.add_argument("output", help="the figure to write (PNG or PDF)")
    args = parser.parse_args(argv)
    plot_run(args.run).savefig(args.output, dpi=120)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
