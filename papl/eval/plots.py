"""The figures of the paper's Fig. 6: tracking-error heatmap and command-area curves."""
from __future__ import annotations

import numpy as np

AREA_THRESHOLDS = np.round(np.linspace(0.0, 1.0, 41), 3)


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def area_curve(records: list[dict], thresholds=AREA_THRESHOLDS) -> np.ndarray:
    """Share of commands with error < threshold and no violation, per threshold."""
    from papl.eval.tracking import area
    return np.array([area(records, float(t)) for t in thresholds])


def heatmap(records: list[dict], path: str, title: str = "", v_values=None, w_values=None) -> str:
    """Error over (c_omega, c_v) with iso-error contours; commands with a violation in red.
    With ``v_values`` / ``w_values`` (a full grid) an image, otherwise a scatter of the commands."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.2, 4.6))
    err = np.array([r["error"] if r["error"] is not None else np.nan for r in records], float)
    viol = np.array([r["violations"] > 0 for r in records])
    cv = np.array([r["c_v"] for r in records]); cw = np.array([r["c_omega"] for r in records])
    vmax = 1.0
    if v_values is not None and w_values is not None and len(records) == len(v_values) * len(w_values) \
            and len(v_values) > 1 and len(w_values) > 1:
        E = err.reshape(len(v_values), len(w_values))
        V = viol.reshape(len(v_values), len(w_values))
        dw = (w_values[1] - w_values[0]) / 2; dv = (v_values[1] - v_values[0]) / 2
        extent = [w_values[0] - dw, w_values[-1] + dw, v_values[0] - dv, v_values[-1] + dv]
        im = ax.imshow(np.where(V, np.nan, E), origin="lower", extent=extent, aspect="auto", cmap="viridis",
                       vmin=0.0, vmax=vmax)
        red = np.zeros(V.shape + (4,)); red[V] = (0.85, 0.1, 0.1, 0.85)
        ax.imshow(red, origin="lower", extent=extent, aspect="auto")
        Ec = np.where(np.isfinite(E) & ~V, E, vmax)          # iso-error lines over commands without violation
        if np.nanmin(Ec) < np.nanmax(Ec):
            cs = ax.contour(w_values, v_values, Ec, levels=[0.1, 0.2, 0.3, 0.5], colors="white", linewidths=0.8)
            ax.clabel(cs, fontsize=7)
    else:
        im = ax.scatter(cw[~viol], cv[~viol], c=err[~viol], cmap="viridis", vmin=0.0, vmax=vmax, s=120,
                        marker="s")
        ax.scatter(cw[viol], cv[viol], c="red", s=120, marker="s", label="violation")
        ax.margins(0.2)
        if viol.any():
            ax.legend(loc="best", fontsize=8, framealpha=0.6)
    fig.colorbar(im, ax=ax, label="tracking error")
    ax.set_xlabel("c_omega (rad/s)"); ax.set_ylabel("c_v (m/s)")
    ax.set_title(title or "tracking error (red: violation)", fontsize=9)
    fig.tight_layout(); fig.savefig(path, dpi=120); plt.close(fig)
    return path


def command_area_plot(curves: dict, path: str, title: str = "command area") -> str:
    """``curves``: name -> records; one line per name (share of commands within each threshold)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.0, 3.8))
    for name, records in curves.items():
        ax.plot(AREA_THRESHOLDS, 100 * area_curve(records), label=name)
    ax.axvline(0.3, color="grey", ls="--", lw=0.8)
    ax.set_xlabel("error threshold"); ax.set_ylabel("commands tracked (%)"); ax.set_ylim(-2, 102)
    ax.set_title(title, fontsize=9); ax.legend(fontsize=8); ax.grid(alpha=0.3)
    fig.tight_layout(); fig.savefig(path, dpi=120); plt.close(fig)
    return path
