#!/usr/bin/env python3
"""Figures of `pshield experiment` from its CSV files alone.

Usage: plot_experiments.py DIR [--quiet]

Reads DIR/sweep.csv, DIR/table1.csv and DIR/fleet.csv (whichever exist) and writes, in DIR,
SVG and PNG files:
  success-agents    mean success vs the number of agents (free space): one line
                    per method (sweep agents) and per k_dyna of Ours (sweep k-dyna)
  success-density   the same vs the obstacle density (4 agents)
  success-sensing   the same vs the sensing range (sweep sensing)
  regret            the cumulative regret R per variant and family
  table1-return     mean return per scenario and method (table1.csv)
  fleet             success and the sum of steps / sum of shortest paths vs
                    the number of agents, one line per method (fleet.csv)
Error bars are 95 % Wilson intervals of the mean success over the instances.

The regret is computed here again from sweep.csv, independently of the C++
code; when DIR/regret.csv exists the two must agree (exit 1 otherwise).
Uses Debian's python3-matplotlib (Agg backend); exit 2 on unreadable input.
"""

import csv
import math
import os
import sys

Z = 1.96


def wilson(p, n):
    if n == 0:
        return 0.0, 1.0
    denom = 1 + Z * Z / n
    centre = (p + Z * Z / (2 * n)) / denom
    half = Z / denom * math.sqrt(max(0.0, p * (1 - p) / n + Z * Z / (4 * n * n)))
    return max(0.0, centre - half), min(1.0, centre + half)


def read_rows(path, needed):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
            header = rows[0].keys() if rows else []
    except OSError as e:
        sys.exit(f"pshield.io.E001: {path}: cannot read the file ({e.strerror})")
    for col in needed:
        if rows and col not in header:
            print(f"pshield.experiment.E002: {path}:1: the header has no column {col}", file=sys.stderr)
            sys.exit(2)
    return rows


def variant(row):
    if row["method"] == "ours" and row["k_dyna"]:
        return f"ours k_dyna={row['k_dyna']}"
    return row["method"]


def success_table(rows):
    """(sweep, family, config, variant) -> list of per-instance success."""
    table = {}
    for r in rows:
        try:
            s = float(r["success"])
        except ValueError:
            print(f"pshield.experiment.E002: success {r['success']!r} is not a number", file=sys.stderr)
            sys.exit(2)
        table.setdefault((r["sweep"], r["family"], r["config"], variant(r)), []).append(s)
    return table


def regret(rows):
    """The paper's R(v) = sum_c max_v' S(v', c) - S(v, c), per (sweep, family)."""
    table = success_table(rows)
    groups = {}
    for (sweep, family, config, v), values in table.items():
        g = groups.setdefault((sweep, family), {})
        g.setdefault(config, {})[v] = sum(values) / len(values)
    out = {}
    for (sweep, family), configs in groups.items():
        variants = sorted({v for c in configs.values() for v in c})
        for v in variants:
            total = 0.0
            for c, by_variant in configs.items():
                if v not in by_variant:
                    print(f"pshield.experiment.E002: {sweep}/{family}: {v} lacks configuration {c}", file=sys.stderr)
                    sys.exit(2)
                total += max(by_variant.values()) - by_variant[v]
            out[(sweep, family, v)] = total
    families = {}
    for (sweep, family) in groups:
        families.setdefault(sweep, []).append(family)
    for sweep, fams in families.items():
        if len(fams) > 1:
            for (s, family, v), r in list(out.items()):
                if s == sweep and family != "all":
                    out[(sweep, "all", v)] = out.get((sweep, "all", v), 0.0) + r
    return out


def check_regret(directory, computed):
    path = os.path.join(directory, "regret.csv")
    if not os.path.exists(path):
        return True
    ok = True
    written = {}
    for r in read_rows(path, ["sweep", "family", "method", "k_dyna", "regret"]):
        written[(r["sweep"], r["family"], variant(r))] = float(r["regret"])
    for key in sorted(set(written) | set(computed)):
        a, b = written.get(key), computed.get(key)
        if a is None or b is None or abs(a - b) > 1e-5:
            print(f"regret mismatch for {key}: regret.csv {a}, recomputed {b}", file=sys.stderr)
            ok = False
    return ok


def save(fig, directory, name, written):
    for ext in ("svg", "png"):
        path = os.path.join(directory, f"{name}.{ext}")
        meta = {"Date": None} if ext == "svg" else {"Software": None}
        fig.savefig(path, metadata=meta, dpi=110)
        written.append(path)


def x_value(config):
    return float(config)


def success_panel(ax, table, panels, xlabel, title):
    """One line per variant of the given (sweep, family) pairs."""
    lines = {}
    for (sweep, family, config, v), values in table.items():
        if (sweep, family) in panels:
            lines.setdefault(v, []).append((x_value(config), values))
    for v in sorted(lines, key=lambda s: (not s.startswith("ours"), s)):
        points = sorted(lines[v], key=lambda t: t[0])
        xs = [p[0] for p in points]
        means = [sum(p[1]) / len(p[1]) for p in points]
        lo = [m - wilson(m, len(p[1]))[0] for m, p in zip(means, points)]
        hi = [wilson(m, len(p[1]))[1] - m for m, p in zip(means, points)]
        ax.errorbar(xs, means, yerr=[lo, hi], marker="o", markersize=3, capsize=2, linewidth=1, label=v)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("mean fraction of agents at their goals")
    ax.set_title(title, fontsize=9)
    ax.set_ylim(-0.02, 1.05)
    ax.grid(alpha=0.3)
    if lines:
        ax.legend(fontsize=7)
    return bool(lines)


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    quiet = "--quiet" in argv
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    directory = args[0]
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "pshield"
    import matplotlib.pyplot as plt

    written = []
    ok = True
    sweep_csv = os.path.join(directory, "sweep.csv")
    table1_csv = os.path.join(directory, "table1.csv")
    fleet_csv = os.path.join(directory, "fleet.csv")
    if not any(os.path.exists(p) for p in (sweep_csv, table1_csv, fleet_csv)):
        print(f"pshield.experiment.E002: {directory}: no sweep.csv, table1.csv or fleet.csv", file=sys.stderr)
        return 2
    if os.path.exists(sweep_csv):
        rows = read_rows(sweep_csv, ["sweep", "family", "config", "method", "k_dyna", "success"])
        table = success_table(rows)
        figures = [
            ("success-agents", "number of agents (free space)", [("agents", "free")], [("k-dyna", "free")]),
            ("success-density", "obstacle density (4 agents)", [("density", "obstacles")], [("k-dyna", "obstacles")]),
            ("success-sensing", "sensing range", [("sensing", "free")], [("sensing", "obstacles")]),
        ]
        for name, xlabel, left, right in figures:
            fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
            left_title = "methods" if name != "success-sensing" else "free space, 8 agents"
            right_title = "Ours, k_stat 7, by k_dyna" if name != "success-sensing" else "4 agents, density 0.2"
            a = success_panel(axes[0], table, left, xlabel, left_title)
            b = success_panel(axes[1], table, right, xlabel, right_title)
            if a or b:
                fig.tight_layout()
                save(fig, directory, name, written)
            plt.close(fig)
        computed = regret(rows)
        ok = check_regret(directory, computed)
        if computed:
            groups = sorted({(s, f) for (s, f, _) in computed})
            ncols = min(4, len(groups))
            nrows = (len(groups) + ncols - 1) // ncols
            fig, axes = plt.subplots(nrows, ncols, figsize=(3.4 * ncols, 3.2 * nrows), squeeze=False)
            flat = [ax for row in axes for ax in row]
            for ax in flat[len(groups):]:
                ax.axis("off")
            for ax, (s, f) in zip(flat, groups):
                items = sorted(((v, r) for (s2, f2, v), r in computed.items() if (s2, f2) == (s, f)),
                               key=lambda t: (not t[0].startswith("ours"), t[0]))
                ax.bar(range(len(items)), [r for _, r in items], color="#4477aa")
                ax.set_xticks(range(len(items)))
                ax.set_xticklabels([v.replace("ours k_dyna=", "k=") for v, _ in items], rotation=45, ha="right",
                                   fontsize=7)
                ax.set_title(f"{s}: {f}", fontsize=9)
                ax.set_ylabel("cumulative regret R")
                ax.set_ylim(bottom=0, top=max([r for _, r in items] + [0.01]) * 1.1)
                ax.grid(axis="y", alpha=0.3)
            fig.tight_layout()
            save(fig, directory, "regret", written)
            plt.close(fig)
    if os.path.exists(table1_csv):
        rows = read_rows(table1_csv, ["scenario", "method", "return"])
        means = {}
        for r in rows:
            means.setdefault(r["scenario"], {}).setdefault(r["method"], []).append(float(r["return"]))
        scenarios = list(means)
        methods = ["iql", "mis", "dynaq", "dmps", "ours"]
        fig, ax = plt.subplots(figsize=(8, 3.8))
        width = 0.16
        for k, m in enumerate(methods):
            ys = [sum(means[s].get(m, [0])) / max(1, len(means[s].get(m, []))) for s in scenarios]
            ax.bar([i + (k - 2) * width for i in range(len(scenarios))], ys, width, label=m)
        ax.set_xticks(range(len(scenarios)))
        ax.set_xticklabels(scenarios, fontsize=8)
        ax.set_ylabel("mean return")
        ax.axhline(0, color="black", linewidth=0.5)
        ax.legend(fontsize=7)
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        save(fig, directory, "table1-return", written)
        plt.close(fig)
    if os.path.exists(fleet_csv):
        rows = read_rows(fleet_csv, ["agents", "method", "arrived", "sum_of_steps", "sum_of_shortest_paths"])
        by = {}
        for r in rows:
            try:
                key = (r["method"], int(r["agents"]))
                # arrived, agents, steps and shortest paths summed over the
                # rows (episodes, draws): the ratio of the sums, as fleet.md
                cell = by.setdefault(key, [0, 0, 0.0, 0.0])
                cell[0] += int(r["arrived"])
                cell[1] += int(r["agents"])
                cell[2] += float(r["sum_of_steps"])
                cell[3] += float(r["sum_of_shortest_paths"] or "nan")
            except (ValueError, ZeroDivisionError):
                print(f"pshield.experiment.E002: {fleet_csv}: a malformed row", file=sys.stderr)
                return 2
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
        methods = sorted({m for m, _ in by}, key=lambda s: (s != "ours", s))
        for m in methods:
            points = sorted((n, c) for (m2, n), c in by.items() if m2 == m)
            xs = [n for n, _ in points]
            ps = [c[0] / c[1] for _, c in points]
            lo = [max(0.0, p - wilson(p, c[1])[0]) for p, (_, c) in zip(ps, points)]
            hi = [max(0.0, wilson(p, c[1])[1] - p) for p, (_, c) in zip(ps, points)]
            axes[0].errorbar(xs, ps, yerr=[lo, hi], marker="o", markersize=3, capsize=2, linewidth=1, label=m)
            ratios = [c[2] / c[3] if c[3] else float("nan") for _, c in points]
            axes[1].plot(xs, ratios, marker="o", markersize=3, linewidth=1, label=m)
        axes[0].set_ylabel("fraction of agents at their goals")
        axes[0].set_ylim(-0.02, 1.05)
        axes[1].set_ylabel("sum of steps / sum of shortest paths")
        axes[1].set_yscale("log")
        axes[1].axhline(1, color="black", linewidth=0.5)
        for ax in axes:
            ax.set_xlabel("number of agents")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.tight_layout()
        save(fig, directory, "fleet", written)
        plt.close(fig)
    if not quiet:
        for p in written:
            print(f"wrote {p}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
