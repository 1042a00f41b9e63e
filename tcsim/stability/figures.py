"""The stability analysis's figures: the bifurcation diagram and the root locus (matplotlib
Figures, no pyplot)."""

from __future__ import annotations

from tcsim.stability.linear import hunting, lateral_modes


def bifurcation_figure(rows, critical=None, arc=None):
    """Amplitude of the worse wheelset at the end of the run [mm] over speed after the small
    and the large disturbance, on the straight and in the arc (if its rows are there), filled
    where it is a sustained cycle (the bifurcation diagram), and the linear hunting damping
    ratio beneath. arc: the :class:`Arc` of the arc's rows, for the legend."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 6), layout="constrained")
    ax, az = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    straight = [r for r in rows if r["track"] == "straight"]
    styles = {("straight", "small"): ("o", "tab:blue"), ("straight", "large"): ("s", "tab:orange"),
              ("arc", "small"): ("^", "tab:green"), ("arc", "large"): ("D", "tab:purple")}
    plotted = False
    for (where, which), (marker, colour) in styles.items():
        sel = [r for r in rows if r["track"] == where and r["cycle"]]
        place = "straight" if where == "straight" else (arc.describe() if arc else "arc")
        for cyclic in (True, False):
            part = [r for r in sel if (r["cycle_" + which] != "none") == cyclic]
            if part:
                ax.plot([r["speed_kmh"] for r in part],
                        [r[f"amplitude_{which}_mm"] for r in part], marker, color=colour,
                        fillstyle="full" if cyclic else "none",
                        label=f"{place}, after the {which} disturbance"
                        + ("" if cyclic else ": decaying"))
                plotted = True
    if plotted:
        ax.legend(loc="upper left", fontsize="small")
    ax.set_ylabel("amplitude at the end of the run [mm]")
    az.plot([r["speed_kmh"] for r in straight], [r["damping_ratio"] for r in straight], "k.-")
    az.axhline(0.0, color="grey", lw=0.8)
    az.set_ylabel("linear damping ratio [-]")
    az.set_xlabel("speed [km/h]")
    for key, style in (("linear_kmh", "--"), ("nonlinear_kmh", ":"),
                       ("nonlinear_arc_kmh", "-.")):
        if critical and critical.get(key) is not None:
            for a in (ax, az):
                a.axvline(critical[key], color="tab:red", ls=style, lw=1)
    ax.set_title("Lateral stability on straight track" + (" and in the arc" if arc else ""))
    return fig


def root_locus_figure(modes):
    """The lateral modes' eigenvalues (real part [1/s] against frequency [Hz]) coloured by
    speed, the hunting mode of each speed ringed; modes: {speed [km/h]: modes}."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 5), layout="constrained")
    ax = fig.subplots()
    speeds_kmh = list(modes)
    for v, ms in modes.items():
        lat = lateral_modes(ms)
        points = ax.scatter([m.eigenvalue.real for m in lat], [m.frequency for m in lat],
                            c=[v] * len(lat), vmin=min(speeds_kmh), vmax=max(speeds_kmh),
                            cmap="viridis", s=14)
        h = hunting(ms)
        ax.plot(h.eigenvalue.real, h.frequency, "o", color="tab:red", fillstyle="none", ms=8)
    fig.colorbar(points, ax=ax, label="speed [km/h]")
    ax.axvline(0.0, color="grey", lw=0.8)
    ax.set_xlabel("real part of the eigenvalue [1/s]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Root locus of the lateral modes (hunting mode ringed)")
    return fig
