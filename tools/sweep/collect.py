"""Collects the cases of a dupin sweep (docs/sweep.md) into results.csv (one row per case) and a
summary plot (PNG, matplotlib's Agg backend: no display needed).

Usage: python3 collect.py CONFIG.json RESULTS.csv SUMMARY.png RESULT.json...
"""
import csv
import json
import math
import os
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FIRST = ["case", "status", "exit_code", "message", "seconds", "command"]


def cell(value):
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (dict, list)):
        return json.dumps(value, sort_keys=True)
    return str(value)


def number(value):
    try:
        x = float(value)
        return x if math.isfinite(x) else None
    except (TypeError, ValueError):
        return None


def main():
    config_path, csv_path, png_path, results = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    with open(config_path) as f:
        config = json.load(f)
    names = config["parameter_names"]
    rows = []
    for path in results:
        with open(path) as f:
            r = json.load(f)
        rows.append(r)
    rows.sort(key=lambda r: r["case"])
    metric_names = []
    for r in rows:
        for key in r["metrics"]:
            if key not in metric_names:
                metric_names.append(key)
    header = FIRST[:1] + names + FIRST[1:] + metric_names
    tmp = f"{csv_path}.tmp{os.getpid()}"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            values = {"case": r["case"], "status": "ok" if r["exit_code"] == 0 else "failed",
                      "exit_code": r["exit_code"], "message": r["message"], "seconds": r["seconds"],
                      "command": r.get("command", "")}
            values.update({n: r["parameters"].get(n) for n in names})
            values.update(r["metrics"])
            w.writerow([cell(values.get(h)) for h in header])
    os.replace(tmp, csv_path)

    # The plot: y columns over the x parameter, one line per combination of the other parameters.
    plot = config.get("plot", {})
    x = plot.get("x", names[0] if names else "case")
    ys = plot.get("y") or config["default_plot_y"]
    ys = [y for y in ([ys] if isinstance(ys, str) else ys)]
    others = [n for n in names if n != x]
    fig, axes = plt.subplots(len(ys), 1, figsize=(7, 2.6 * len(ys) + 0.6), squeeze=False)
    failed = [r for r in rows if r["exit_code"] != 0]
    for ax, y in zip(axes[:, 0], ys):
        series = {}
        for r in rows:
            label = ", ".join(f"{n}={cell(r['parameters'].get(n))}" for n in others)
            xv = r["parameters"].get(x) if x != "case" else r["case"]
            yv = r["seconds"] if y == "seconds" else r["metrics"].get(y)
            series.setdefault(label, []).append((xv, number(yv), r["exit_code"]))
        failures = []
        for label, points in series.items():
            numeric = all(number(p[0]) is not None for p in points)
            points.sort(key=lambda p: number(p[0]) if numeric else str(p[0]))
            ok = [(p[0] if numeric else str(p[0]), p[1]) for p in points if p[1] is not None and p[2] == 0]
            if ok:
                ax.plot([p[0] for p in ok], [p[1] for p in ok], marker="o", label=label or None)
            failures += [p[0] if numeric else str(p[0]) for p in points if p[2] != 0]
        values = [v for pts in series.values() for _, v, code in pts if v is not None and code == 0]
        if values and min(values) > 0 and max(values) / min(values) > 1e3:
            ax.set_yscale("log")  # gaps, errors: many decades
        if failures:  # failed cases as red crosses on the bottom edge
            ax.plot(failures, [ax.get_ylim()[0]] * len(failures), "rx", markersize=9, clip_on=False)
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.grid(True, alpha=0.3)
        if any(others) and len(series) <= 12:
            ax.legend(fontsize=7)
    title = config.get("name") or "dupin sweep"
    title += f": {len(rows)} cases, {len(failed)} failed" + (" (red x)" if failed else "")
    fig.suptitle("\n".join(textwrap.wrap(title, 90)), fontsize=10)
    fig.tight_layout()
    tmp = f"{png_path}.tmp{os.getpid()}.png"
    fig.savefig(tmp, dpi=100)
    os.replace(tmp, png_path)


if __name__ == "__main__":
    main()
