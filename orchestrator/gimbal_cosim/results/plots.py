"""A run's PNG plots: the scenario's ``plots`` entries, or one figure per instance."""
from pathlib import Path


def plot_results(out_dir, names, data, plots, units, title, types=None):
    """PNG plots: one per scenario ``plots`` entry, or one per instance.

    ``types`` gives a column's FMI type: Integers, Enumerations and Booleans
    are drawn as steps (held values), Strings are left out of the default
    figures (the scenario check refuses them in ``plots``).

    Returns the written file names.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    col = {n: i for i, n in enumerate(names)}
    types = types or {}
    t = data[:, 0]
    written = []

    def style(s):
        return {} if types.get(s, "Real") == "Real" else {"drawstyle": "steps-post"}
    if plots:
        for p in plots:
            fig, ax = plt.subplots(figsize=(9, 4.5))
            xs = p.x or [None] * len(p.signals)
            keep = slice(None) if p.t_from is None else t >= p.t_from
            for s, xsig in zip(p.signals, xs):
                unit = units.get(s)
                label = f"{s} [{unit}]" if unit else s
                if xsig is None:
                    ax.plot(t[keep], data[keep, col[s]], label=label, **style(s))
                else:
                    ax.plot(data[keep, col[xsig]], data[keep, col[s]], label=f"{label} vs {xsig}")
            if p.x:
                ax.set_xlabel(", ".join(sorted({f"[{units.get(x) or '-'}]" for x in p.x})))
                if p.equal_axes:
                    ax.set_aspect("equal", adjustable="datalim")
            else:
                ax.set_xlabel("time [s]")
            ax.set_ylabel(p.ylabel or ", ".join(sorted({units.get(s) or "-" for s in p.signals})))
            ax.set_title(p.title)
            ax.grid(True)
            ax.legend(loc="best", fontsize=8)
            fig.suptitle(title, fontsize=9)
            fig.tight_layout()
            fig.savefig(Path(out_dir) / p.file, dpi=110)
            plt.close(fig)
            written.append(p.file)
        return written
    # Default: a figure per instance, a panel per unit.
    by_inst = {}
    for n in names[1:]:
        if types.get(n) == "String":
            continue
        by_inst.setdefault(n.split(".")[0], {}).setdefault(units.get(n) or "-", []).append(n)
    for inst, groups in by_inst.items():
        fig, axes = plt.subplots(len(groups), 1, figsize=(9, 2.3 * len(groups) + 0.8), sharex=True,
                                 squeeze=False)
        for ax, (unit, sigs) in zip(axes[:, 0], groups.items()):
            for s in sigs:
                ax.plot(t, data[:, col[s]], label=s.split(".", 1)[1], **style(s))
            ax.set_ylabel(unit)
            ax.grid(True)
            ax.legend(loc="upper right", fontsize=7, ncol=2)
        axes[-1, 0].set_xlabel("time [s]")
        fig.suptitle(f"{inst} -- {title}", fontsize=9)
        fig.tight_layout()
        fname = f"{inst}.png"
        fig.savefig(Path(out_dir) / fname, dpi=100)
        plt.close(fig)
        written.append(fname)
    return written
