"""The design report of ``python -m ams design``: a self-contained HTML page (figures
embedded as base64 PNG), a Markdown copy (figures as PNG files beside it), and every
number as CSV (one row per operating point) and JSON, written into one folder.

Figures (:func:`figures`): the load over one revolution (reflected inertia and
process torque), the RMS motor torque per point for the three cases, the envelope
sizing (mean and worst RMS over the candidate unit amplitudes) and the motor torque
over time at one point. SI units, angles in rad.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..core.checks import check_instance
from .machine import Machine
from .run import CASES, DesignRun, failures

#: Figure names and captions of the report.
FIGURES = {
    "load": "The load over one revolution of the drive shaft: reflected inertia J and "
            "process torque T_load (the model's Fourier fit).",
    "rms": "RMS motor torque per operating point: no spring, sinusoidal spring "
           "(co-designed per point) and adaptive spring (one unit amplitude, unit angles "
           "per point).",
    "sizing": "Envelope sizing of the adaptive spring: weighted mean and worst RMS motor "
              "torque over the candidate unit amplitudes.",
    "torque": "Motor torque over the OCP cycle at one operating point.",
}
LABELS = {"none": "no spring", "sine": "sinusoidal spring", "adaptive": "adaptive spring"}
#: Figure width (in): at most 7 in, so that the fonts keep their size on a page.
WIDTH = 6.8
#: Legends go above the axes, off the data.
LEGEND_ABOVE = {"fontsize": 9, "ncol": 3, "loc": "lower right", "bbox_to_anchor": (1.0, 1.0),
                "frameon": False}

#: The report's tables: (title, [(key of :func:`point_rows`, header in words with unit)]).
TABLES = (
    ("RMS and peak motor torque", [
        ("point", "point"), ("rpm", "speed (rpm)"), ("theta_init_rad", "θ_init (rad)"),
        ("none_rms_Nm", "RMS, no spring (N m)"), ("sine_rms_Nm", "RMS, sinusoidal (N m)"),
        ("adaptive_rms_Nm", "RMS, adaptive (N m)"), ("none_peak_Nm", "peak, no spring (N m)"),
        ("adaptive_peak_Nm", "peak, adaptive (N m)")]),
    ("Energy and the adaptive spring's setting", [
        ("point", "point"), ("none_energy_J", "energy, no spring (J)"),
        ("adaptive_energy_J", "energy, adaptive (J)"),
        ("unit_angle_1_rad", "unit angle φ1 (rad)"), ("unit_angle_2_rad", "unit angle φ2 (rad)"),
        ("saving_per_rev_J", "saving per revolution (J)"),
        ("breakeven_s", "break-even of the pre-set energy (s)")]),
)


def point_rows(result: DesignRun) -> list[dict]:
    """One dict per operating point with every per-point number (SI units, rad)."""
    rows = []
    for i in range(result.rpm.size):
        row = {"point": i, "rpm": float(result.rpm[i]), "theta_init_rad": float(
            result.theta_init[i]), "weight": float(result.weights[i])}
        for c in CASES:
            row[f"{c}_success"] = bool(getattr(result, f"{c}_success")[i])
            for f, unit in (("rms", "Nm"), ("peak", "Nm"), ("energy", "J")):
                row[f"{c}_{f}_{unit}"] = float(getattr(result, f"{c}_{f}")[i])
        row.update(sine_amplitude_Nm=float(result.sine_amplitude[i]),
                   sine_phase_rad=float(result.sine_phase[i]),
                   unit_angle_1_rad=float(result.phi1[i]), unit_angle_2_rad=float(result.phi2[i]),
                   resultant_Nm=float(result.resultant[i]),
                   resultant_phase_rad=float(result.resultant_phase[i]),
                   saving_per_rev_J=float(result.saving_per_rev[i]),
                   breakeven_s=float(result.breakeven[i]))
        rows.append(row)
    return rows


def summary(machine: Machine, result: DesignRun) -> dict:
    """The machine-wide numbers (SI units)."""
    w = result.weights

    def mean(c: str) -> float:
        return float(np.sum(w * getattr(result, f"{c}_rms")))

    return {"machine": machine.name, "description": machine.description, "kind": machine.kind,
            "points": int(result.rpm.size), "mean_rms_none_Nm": mean("none"),
            "mean_rms_sine_Nm": mean("sine"), "mean_rms_adaptive_Nm": mean("adaptive"),
            "unit_amplitude_Nm": result.unit_amplitude, "unit_amplitude_sized": result.sized,
            "spring_order": machine.order, "rotor_inertia_two_units_kgm2": result.rotor_inertia,
            "preset_energy_J": result.preset_energy,
            "fe_unit_axial_length_m": result.fe_length,
            "fe_rotor_inertia_two_units_kgm2": result.fe_rotor_inertia,
            "sizing_amplitudes_Nm": result.sizing_amplitudes.tolist(),
            "sizing_mean_rms_Nm": result.sizing_mean_rms.tolist(),
            "sizing_worst_rms_Nm": result.sizing_worst_rms.tolist(),
            "failures": failures(result)}


def figures(result: DesignRun) -> dict[str, plt.Figure]:
    """The report's figures by name (see :data:`FIGURES`)."""
    out = {}
    fig, ax = plt.subplots(1, 2, figsize=(WIDTH, 3.0))
    ax[0].plot(result.angle, result.load_inertia)
    ax[0].set(xlabel="shaft angle (rad)", ylabel="J (kg m$^2$)")
    ax[1].plot(result.angle, result.load_torque)
    ax[1].set(xlabel="shaft angle (rad)", ylabel="T_load (N m)")
    fig.tight_layout()
    out["load"] = fig
    fig, ax = plt.subplots(figsize=(WIDTH, 3.4))
    x = np.arange(result.rpm.size)
    for k, c in enumerate(CASES):
        ax.bar(x + (k - 1) * 0.27, getattr(result, f"{c}_rms"), 0.27, label=LABELS[c])
    ax.set_xticks(x, [f"{r:g}\n{t:.2f}" for r, t in zip(result.rpm, result.theta_init,
                                                         strict=True)], fontsize=9)
    ax.set(xlabel="speed (rpm) / initial crank angle θ_init (rad)",
           ylabel="RMS motor torque (N m)")
    ax.legend(**LEGEND_ABOVE)
    fig.tight_layout()
    out["rms"] = fig
    fig, ax = plt.subplots(figsize=(5, 3.2))
    if result.sizing_amplitudes.size:
        ax.plot(result.sizing_amplitudes, result.sizing_mean_rms, "o-", label="weighted mean")
        ax.plot(result.sizing_amplitudes, result.sizing_worst_rms, "s--", label="worst point")
        ax.axvline(result.unit_amplitude, color="k", lw=0.8, label="chosen")
        ax.legend(**LEGEND_ABOVE)
    else:
        ax.text(0.5, 0.5, f"unit amplitude given: {result.unit_amplitude:g} N m",
                ha="center", transform=ax.transAxes)
    ax.set(xlabel="unit amplitude A (N m)", ylabel="RMS motor torque (N m)")
    fig.tight_layout()
    out["sizing"] = fig
    fig, ax = plt.subplots(figsize=(WIDTH, 3.2))
    t = result.time[:-1] if result.time.size else np.zeros(0)
    for c in CASES:
        tq = getattr(result, f"{c}_torque")
        if tq.size == t.size and t.size:
            ax.plot(t, tq, lw=0.9, label=LABELS[c])
    i = result.show
    ax.set(xlabel="time (s)", ylabel="motor torque (N m)")
    ax.set_title(f"{result.rpm[i]:g} rpm, θ_init = {result.theta_init[i]:.3g} rad",
                 fontsize=9, loc="left")
    ax.legend(**LEGEND_ABOVE)
    fig.tight_layout()
    out["torque"] = fig
    return out


def _png(fig: plt.Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight", pad_inches=0.05)
    plt.close(fig)
    return buf.getvalue()


def _fmt(v: object) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if v == np.inf:
            return "never"
        text = f"{v:.4g}"
        return "0" if float(text) == 0 else text  # never "-0"
    return str(v)


def _table_md(rows: list[dict], columns: list[tuple[str, str]]) -> str:
    """A Markdown table, one line per operating point, headers in words."""
    lines = ["| " + " | ".join(h for _, h in columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_fmt(r[k]) for k, _ in columns) + " |" for r in rows]
    return "\n".join(lines)


def table_html(rows: list[dict], columns: list[tuple[str, str]]) -> str:
    """An HTML table of :func:`point_rows` (SI units, rad), one row per operating point,
    headers in words with units, in a box that scrolls if it is wide."""
    head = "".join(f"<th>{html.escape(h)}</th>" for _, h in columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r[k]))}</td>" for k, _ in columns)
                   + "</tr>" for r in rows)
    return (f"<div class='wide'><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody>"
            "</table></div>")


def write_report(machine: Machine, result: DesignRun, out: Path) -> dict[str, Path]:
    """Write ``report.html``, ``report.md`` (with ``fig_*.png``), ``points.csv`` and
    ``design.json`` into ``out``; returns their paths by name."""
    for name, value, kind in (("machine", machine, Machine), ("result", result, DesignRun)):
        check_instance(name, value, kind)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = point_rows(result)
    summ = summary(machine, result)
    paths = {"csv": out / "points.csv", "json": out / "design.json", "md": out / "report.md",
             "html": out / "report.html"}
    with open(paths["csv"], "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    paths["json"].write_text(json.dumps({"summary": summ, "points": rows}, indent=1,
                                        default=float) + "\n")
    pngs = {name: _png(fig) for name, fig in figures(result).items()}
    head = [f"# Adaptive-spring design: {machine.name}", "", machine.description, "",
            f"Mechanism: {machine.kind}; {summ['points']} operating points; spring order "
            f"{machine.order}.", "",
            f"- weighted mean RMS motor torque: no spring {summ['mean_rms_none_Nm']:.4g} N m, "
            f"sinusoidal spring {summ['mean_rms_sine_Nm']:.4g} N m, adaptive spring "
            f"{summ['mean_rms_adaptive_Nm']:.4g} N m",
            f"- unit amplitude A = {result.unit_amplitude:.4g} N m "
            f"({'sized over the envelope' if result.sized else 'given'}); rotor inertia of "
            f"the two units (Eq. 6) {result.rotor_inertia:.4g} kg m²; pre-set energy "
            f"{result.preset_energy:.4g} J",
            "- FE unit: " + (f"axial length {result.fe_length * 1e3:.4g} mm per unit, rotor "
                             f"inertia {result.fe_rotor_inertia:.4g} kg m² for two (the 10 N m"
                             " design's cross-section scaled by Eq. 12)"
                             if np.isfinite(float(result.fe_length))
                             else "not available (the FE "
                             "design of the 10 N m unit is not in the cache)"), ""]
    if summ["failures"]:
        head += ["Points that cannot be driven within the limits:", ""]
        head += [f"- {line}" for line in summ["failures"]] + [""]
    md = list(head) + ["## Operating points", ""]
    body = list(md)
    for title, columns in TABLES:
        md += [f"### {title}", "", _table_md(rows, columns), ""]
        body += [f"### {title}", table_html(rows, columns)]
    for k, (name, caption) in enumerate(FIGURES.items(), start=1):
        (out / f"fig_{name}.png").write_bytes(pngs[name])
        md += [f"![Figure {k}](fig_{name}.png)", "", f"Figure {k}: {caption}", ""]
        b64 = base64.b64encode(pngs[name]).decode()
        body += [f'<figure><img src="data:image/png;base64,{b64}"/><figcaption>Figure {k}: '
                 f"{html.escape(caption)}</figcaption></figure>"]
    paths["md"].write_text("\n".join(md) + "\n")
    paths["html"].write_text(html_page(body))
    return paths


def html_page(lines: list[str]) -> str:
    """The report page from its lines (Markdown headings, paragraphs, list items, and
    HTML tables and figures as they come; numbers in SI units)."""
    out: list[str] = []
    items: list[str] = []
    for line in lines:
        if items and not line.startswith("- "):
            out.append("<ul>" + "".join(items) + "</ul>")
            items = []
        if line.startswith("# "):
            out.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("## "):
            out.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("### "):
            out.append(f"<h3>{html.escape(line[4:])}</h3>")
        elif line.startswith("- "):
            items.append(f"<li>{html.escape(line[2:])}</li>")
        elif line.startswith(("<figure>", "<div class='wide'>")):
            out.append(line)
        elif line:
            out.append(f"<p>{html.escape(line)}</p>")
    if items:
        out.append("<ul>" + "".join(items) + "</ul>")
    style = ("body{font-family:sans-serif;margin:0}main{max-width:60em;margin:auto;"
             "padding:0 1em}.wide{max-width:100%;overflow-x:auto}table{border-collapse:"
             "collapse;font-size:85%}td,th{border:1px solid #ccc;padding:2px 6px;"
             "text-align:right}th{vertical-align:bottom}figure{margin:1em 0}"
             "img{max-width:100%}")
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>Adaptive-spring design"
            f"</title><style>{style}</style></head><body><main>" + "\n".join(out)
            + "</main></body></html>\n")
